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
  colour_blocks(T, num_nodes);
}

/// Blocks of kBlockTets tets in the order of their smallest node, then a greedy colouring of the blocks in
/// that order: each takes the smallest colour that no block sharing one of its nodes has.
void BlockPattern::colour_blocks(const Eigen::MatrixX4i& T, Index num_nodes) {
  const auto num_tets = static_cast<std::size_t>(T.rows());
  block_elements_.resize(num_tets);
  for (std::size_t e = 0; e < num_tets; ++e) block_elements_[e] = static_cast<int>(e);
  const auto min_node = [&T](int e) { return T.row(e).minCoeff(); };
  std::stable_sort(block_elements_.begin(), block_elements_.end(),
                   [&](int a, int b) { return min_node(a) < min_node(b); });
  const std::size_t num_blocks = (num_tets + kBlockTets - 1) / kBlockTets;
  block_begin_.resize(num_blocks + 1);
  for (std::size_t b = 0; b <= num_blocks; ++b)
    block_begin_[b] = static_cast<int>(std::min(b * kBlockTets, num_tets));

  std::vector<std::vector<int>> blocks_of_node(static_cast<std::size_t>(num_nodes));
  for (std::size_t b = 0; b < num_blocks; ++b)
    for (int e : block(static_cast<int>(b)))
      for (int a = 0; a < 4; ++a) {
        auto& list = blocks_of_node[static_cast<std::size_t>(T(e, a))];
        if (list.empty() || list.back() != static_cast<int>(b)) list.push_back(static_cast<int>(b));
      }
  std::vector<int> colour(num_blocks, -1);
  std::vector<std::size_t> taken_by;  // taken_by[c] == b: colour c is used by a neighbour of block b
  for (std::size_t b = 0; b < num_blocks; ++b) {
    for (int e : block(static_cast<int>(b)))
      for (int a = 0; a < 4; ++a)
        for (int other : blocks_of_node[static_cast<std::size_t>(T(e, a))]) {
          const int c = colour[static_cast<std::size_t>(other)];
          if (c >= 0) taken_by[static_cast<std::size_t>(c)] = b;
        }
    std::size_t c = 0;
    while (c < taken_by.size() && taken_by[c] == b) ++c;
    if (c == taken_by.size()) {
      taken_by.push_back(num_blocks);
      colours_.emplace_back();
    }
    colour[b] = static_cast<int>(c);
    colours_[c].push_back(static_cast<int>(b));
  }
}

void BlockPattern::zero_values(SparseMatrix& M) const {
  double* values = M.valuePtr();
  const Index nnz = M.nonZeros();
#pragma omp parallel for schedule(static)
  for (Index i = 0; i < nnz; ++i) values[i] = 0.0;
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
