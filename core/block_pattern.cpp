#include "core/block_pattern.hpp"

#include <algorithm>

namespace softinv {

BlockPattern::BlockPattern(const Eigen::MatrixX4i& T, Index num_nodes) {
  // Node adjacency, sorted and unique per node.
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(num_nodes));
  for (Index e = 0; e < T.rows(); ++e) {
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) adj[static_cast<std::size_t>(T(e, b))].push_back(T(e, a));
    }
  }
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  const Index n = 3 * num_nodes;
  Index nnz = 0;
  for (const auto& a : adj) nnz += 9 * static_cast<Index>(a.size());
  pattern_.resize(n, n);
  pattern_.resizeNonZeros(nnz);
  int* outer = pattern_.outerIndexPtr();
  int* inner = pattern_.innerIndexPtr();
  Index pos = 0;
  for (Index j = 0; j < num_nodes; ++j) {
    for (int q = 0; q < 3; ++q) {
      outer[3 * j + q] = static_cast<int>(pos);
      for (int i : adj[static_cast<std::size_t>(j)]) {
        for (int p = 0; p < 3; ++p) inner[pos++] = 3 * i + p;
      }
    }
  }
  outer[n] = static_cast<int>(pos);
  std::fill(pattern_.valuePtr(), pattern_.valuePtr() + nnz, 0.0);

  diagonal_.resize(static_cast<std::size_t>(n));
  for (Index c = 0; c < n; ++c) {
    const int* begin = inner + outer[c];
    const int* end = inner + outer[c + 1];
    diagonal_[static_cast<std::size_t>(c)] = static_cast<Index>(std::lower_bound(begin, end, c) - inner);
  }
  by_column_node_.resize(static_cast<std::size_t>(num_nodes));
  for (Index e = 0; e < T.rows(); ++e) {
    for (int b = 0; b < 4; ++b) {
      const int j = T(e, b);
      const auto& aj = adj[static_cast<std::size_t>(j)];
      for (int a = 0; a < 4; ++a) {
        const auto slot = std::lower_bound(aj.begin(), aj.end(), T(e, a)) - aj.begin();
        by_column_node_[static_cast<std::size_t>(j)].push_back(
            {static_cast<int>(e), a, b, outer[3 * j] + 3 * static_cast<Index>(slot)});
      }
    }
  }
}

void BlockPattern::assemble(const std::vector<Eigen::Matrix<double, 12, 12>>& Ke, SparseMatrix& M) const {
  double* values = M.valuePtr();
  const int* outer = M.outerIndexPtr();
  const auto num_nodes = static_cast<Index>(by_column_node_.size());
#pragma omp parallel for schedule(static)
  for (Index j = 0; j < num_nodes; ++j) {
    std::fill(values + outer[3 * j], values + outer[3 * j + 3], 0.0);
    for (const Contribution& c : by_column_node_[static_cast<std::size_t>(j)]) {
      const auto& K = Ke[static_cast<std::size_t>(c.element)];
      for (int q = 0; q < 3; ++q) {
        // column 3j+q starts (outer[3j+q] − outer[3j]) after column 3j; blocks sit at the same slot.
        double* dst = values + c.offset + (outer[3 * j + q] - outer[3 * j]);
        for (int p = 0; p < 3; ++p) dst[p] += K(3 * c.local_a + p, 3 * c.local_b + q);
      }
    }
  }
}

std::vector<Index> BlockPattern::entries_touching(const std::vector<bool>& dof_mask) const {
  std::vector<Index> out;
  const int* outer = pattern_.outerIndexPtr();
  const int* inner = pattern_.innerIndexPtr();
  for (Index c = 0; c < pattern_.cols(); ++c) {
    for (Index k = outer[c]; k < outer[c + 1]; ++k) {
      if (dof_mask[static_cast<std::size_t>(c)] || dof_mask[static_cast<std::size_t>(inner[k])]) out.push_back(k);
    }
  }
  return out;
}

}  // namespace softinv
