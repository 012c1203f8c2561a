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
  T_ = T;
  block_offset_.resize(static_cast<std::size_t>(T.rows()));
  for (Index e = 0; e < T.rows(); ++e) {
    for (int b = 0; b < 4; ++b) {
      const int j = T(e, b);
      const auto& aj = adj[static_cast<std::size_t>(j)];
      for (int a = 0; a < 4; ++a) {
        const auto slot = std::lower_bound(aj.begin(), aj.end(), T(e, a)) - aj.begin();
        block_offset_[static_cast<std::size_t>(e)][static_cast<std::size_t>(4 * b + a)] =
            outer[3 * j] + 3 * static_cast<int>(slot);
      }
    }
  }
  colour_elements(T, num_nodes);
}

/// Greedy colouring in element order: each tet takes the smallest colour no tet sharing one of its nodes has.
void BlockPattern::colour_elements(const Eigen::MatrixX4i& T, Index num_nodes) {
  std::vector<std::vector<int>> tets_of_node(static_cast<std::size_t>(num_nodes));
  for (Index e = 0; e < T.rows(); ++e)
    for (int a = 0; a < 4; ++a)
      tets_of_node[static_cast<std::size_t>(T(e, a))].push_back(static_cast<int>(e));
  std::vector<int> colour(static_cast<std::size_t>(T.rows()), -1);
  std::vector<Index> taken_by;  // taken_by[c] == e: colour c is used by a neighbour of e
  for (Index e = 0; e < T.rows(); ++e) {
    for (int a = 0; a < 4; ++a) {
      for (int other : tets_of_node[static_cast<std::size_t>(T(e, a))]) {
        const int c = colour[static_cast<std::size_t>(other)];
        if (c >= 0) taken_by[static_cast<std::size_t>(c)] = e;
      }
    }
    std::size_t c = 0;
    while (c < taken_by.size() && taken_by[c] == e) ++c;
    if (c == taken_by.size()) {
      taken_by.push_back(-1);
      colours_.emplace_back();
    }
    colour[static_cast<std::size_t>(e)] = static_cast<int>(c);
    colours_[c].push_back(static_cast<int>(e));
  }
}

void BlockPattern::add_element(int e, const Eigen::Matrix<double, 12, 12>& K, SparseMatrix& M) const {
  double* values = M.valuePtr();
  const int* outer = M.outerIndexPtr();
  const auto& offset = block_offset_[static_cast<std::size_t>(e)];
  for (int b = 0; b < 4; ++b) {
    const int j = T_(e, b);
    // column 3j+q starts (outer[3j+q] − outer[3j]) after column 3j; blocks sit at the same slot.
    const int stride[3] = {0, outer[3 * j + 1] - outer[3 * j], outer[3 * j + 2] - outer[3 * j]};
    for (int a = 0; a < 4; ++a) {
      for (int q = 0; q < 3; ++q) {
        double* dst = values + offset[static_cast<std::size_t>(4 * b + a)] + stride[q];
        for (int p = 0; p < 3; ++p) dst[p] += K(3 * a + p, 3 * b + q);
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
