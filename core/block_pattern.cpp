#include "core/block_pattern.hpp"

#include <algorithm>
#include <cstdint>
#include <utility>

namespace softinv {

namespace {

/// Spreads the low 21 bits of v to every third bit.
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

/// The tets in the Morton (Z-curve) order of their centroids on a 2²¹ grid over the bounding box.
std::vector<int> order_by_morton(const Eigen::MatrixX4i& T, const Eigen::MatrixX3d& V) {
  const Eigen::RowVector3d lo = V.colwise().minCoeff();
  const double extent = std::max((V.colwise().maxCoeff() - lo).maxCoeff(), 1e-300);
  const double scale = static_cast<double>((1 << 21) - 1) / extent;
  std::vector<std::uint64_t> key(static_cast<std::size_t>(T.rows()));
  for (Index e = 0; e < T.rows(); ++e) {
    Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
    for (int a = 0; a < 4; ++a) c += V.row(T(e, a));
    const Eigen::RowVector3d g = (0.25 * c - lo) * scale;
    key[static_cast<std::size_t>(e)] = spread_bits(static_cast<std::uint64_t>(g.x())) |
                                       spread_bits(static_cast<std::uint64_t>(g.y())) << 1 |
                                       spread_bits(static_cast<std::uint64_t>(g.z())) << 2;
  }
  std::vector<int> order(key.size());
  for (std::size_t e = 0; e < order.size(); ++e) order[e] = static_cast<int>(e);
  std::stable_sort(order.begin(), order.end(), [&key](int a, int b) {
    return key[static_cast<std::size_t>(a)] < key[static_cast<std::size_t>(b)];
  });
  return order;
}

}  // namespace

BlockPattern::BlockPattern(const Eigen::MatrixX4i& T, const Eigen::MatrixX3d& V) {
  build(T, V.rows());
  colour_blocks(T, V.rows(), order_by_morton(T, V));
}

void BlockPattern::build(const Eigen::MatrixX4i& T, Index num_nodes) {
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
}

/// Blocks of kBlockTets consecutive tets of `order`, then a greedy colouring of the blocks in that order:
/// each takes the smallest colour that no block sharing one of its nodes has.
void BlockPattern::colour_blocks(const Eigen::MatrixX4i& T, Index num_nodes, std::vector<int> order) {
  const auto num_tets = static_cast<std::size_t>(T.rows());
  block_elements_ = std::move(order);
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
