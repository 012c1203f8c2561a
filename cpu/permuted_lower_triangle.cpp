/// @file permuted_lower_triangle.cpp
#include "cpu/permuted_lower_triangle.hpp"

#include <algorithm>
#include <numeric>

#include "cpu/cholmod_view.hpp"

namespace softinv::cpu {

void PermutedLowerTriangle::analyze(const SparseMatrix& A, const int* perm) {
  const Index n = A.rows();
  std::vector<int> iperm(static_cast<std::size_t>(n));
  for (Index k = 0; k < n; ++k) iperm[static_cast<std::size_t>(perm[k])] = static_cast<int>(k);
  // Entry e of A at (r, c) goes to row max(iperm r, iperm c) of column min(iperm r, iperm c).
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  std::vector<int> row_of, col_of, entries;
  p_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (Index c = 0; c < n; ++c)
    for (int e = outer[c]; e < outer[c + 1]; ++e) {
      const int pr = iperm[static_cast<std::size_t>(inner[e])], pc = iperm[static_cast<std::size_t>(c)];
      if (pr < pc) continue;
      entries.push_back(e);
      row_of.push_back(pr);
      col_of.push_back(pc);
      ++p_[static_cast<std::size_t>(pc) + 1];
    }
  std::partial_sum(p_.begin(), p_.end(), p_.begin());
  std::vector<int> order(entries.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return col_of[static_cast<std::size_t>(a)] != col_of[static_cast<std::size_t>(b)]
               ? col_of[static_cast<std::size_t>(a)] < col_of[static_cast<std::size_t>(b)]
               : row_of[static_cast<std::size_t>(a)] < row_of[static_cast<std::size_t>(b)];
  });
  i_.resize(order.size());
  source_.resize(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    i_[k] = row_of[static_cast<std::size_t>(order[k])];
    source_[k] = entries[static_cast<std::size_t>(order[k])];
  }
  x_.assign(order.size(), 0.0);
  view_ = symmetric_lower_view(n, x_.size(), p_.data(), i_.data(), x_.data());
}

void PermutedLowerTriangle::gather(const SparseMatrix& A) {
  const double* values = A.valuePtr();
  for (std::size_t k = 0; k < x_.size(); ++k) x_[k] = values[source_[k]];
}

}  // namespace softinv::cpu
