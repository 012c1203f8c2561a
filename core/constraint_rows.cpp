/// @file constraint_rows.cpp
#include "core/constraint_rows.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "core/errors.hpp"

namespace softinv {

ConstraintRows::ConstraintRows(std::vector<Index> body_dofs) { reset(std::move(body_dofs)); }

void ConstraintRows::reset(std::vector<Index> body_dofs) {
  for (std::size_t b = 0; b < body_dofs.size(); ++b) {
    if (body_dofs[b] < 0 || body_dofs[b] > std::numeric_limits<int>::max()) {
      throw InvalidArgument("ConstraintRows: expected a DoF count in [0, 2^31) for body " + std::to_string(b) +
                            ", got " + std::to_string(body_dofs[b]));
    }
  }
  body_dofs_ = std::move(body_dofs);
  entries_.resize(body_dofs_.size());
  clear();
}

void ConstraintRows::clear() {
  for (auto& e : entries_) e.clear();
  delta_.clear();
}

void ConstraintRows::check_body(int body, const char* where) const {
  if (body < 0 || body >= num_bodies()) {
    throw InvalidArgument(std::string("ConstraintRows::") + where + ": expected a body in [0, " +
                          std::to_string(num_bodies()) + "), got " + std::to_string(body));
  }
}

Index ConstraintRows::add_row(double delta_free) {
  if (!std::isfinite(delta_free)) {
    throw InvalidArgument("ConstraintRows::add_row: expected a finite free value for row " +
                          std::to_string(num_rows()) + ", got " + std::to_string(delta_free));
  }
  if (num_rows() >= std::numeric_limits<int>::max()) throw InvalidArgument("ConstraintRows::add_row: too many rows");
  delta_.push_back(delta_free);
  return num_rows() - 1;
}

void ConstraintRows::add_entry(Index row, int body, Index dof, double value) {
  check_body(body, "add_entry");
  if (row < 0 || row >= num_rows()) {
    throw InvalidArgument("ConstraintRows::add_entry: expected a row in [0, " + std::to_string(num_rows()) +
                          "), got " + std::to_string(row));
  }
  const Index n = body_dofs(body);
  if (dof < 0 || dof >= n) {
    throw InvalidArgument("ConstraintRows::add_entry: expected a DoF of body " + std::to_string(body) + " in [0, " +
                          std::to_string(n) + "), got " + std::to_string(dof) + " (row " + std::to_string(row) + ")");
  }
  if (!std::isfinite(value)) {
    throw InvalidArgument("ConstraintRows::add_entry: expected a finite value at row " + std::to_string(row) +
                          ", body " + std::to_string(body) + ", DoF " + std::to_string(dof) + ", got " +
                          std::to_string(value));
  }
  if (value == 0.0) return;
  entries_[static_cast<std::size_t>(body)].push_back({static_cast<int>(row), static_cast<int>(dof), value});
}

void ConstraintRows::add_point(Index row, const BodyPoint& p, const Vec3& dir, double sign) {
  if (p.body < 0) return;
  for (std::size_t i = 0; i < p.nodes.size(); ++i) {
    if (p.nodes[i] < 0) continue;
    const double w = sign * p.weights[i];
    for (int k = 0; k < 3; ++k) add_entry(row, p.body, 3 * p.nodes[i] + k, w * dir[k]);
  }
}

void ConstraintRows::jacobian(int body, const std::vector<bool>& fixed, SparseRowMatrix& H) const {
  check_body(body, "jacobian");
  const Index n = body_dofs(body);
  if (!fixed.empty() && static_cast<Index>(fixed.size()) != n) {
    throw InvalidArgument("ConstraintRows::jacobian: expected a fixed-DoF mask of size " + std::to_string(n) +
                          " for body " + std::to_string(body) + ", got " + std::to_string(fixed.size()));
  }
  const auto& entries = entries_[static_cast<std::size_t>(body)];
  const auto is_free = [&](int dof) { return fixed.empty() || !fixed[static_cast<std::size_t>(dof)]; };
  // Counting sort by column (fixed DoFs dropped) ...
  std::vector<int> column_start(static_cast<std::size_t>(n) + 1, 0);
  for (const Entry& e : entries)
    if (is_free(e.dof)) ++column_start[static_cast<std::size_t>(e.dof) + 1];
  for (Index c = 0; c < n; ++c) column_start[c + 1] += column_start[c];
  const int kept = column_start.back();
  std::vector<Entry> by_column(static_cast<std::size_t>(kept));
  for (const Entry& e : entries)
    if (is_free(e.dof)) by_column[static_cast<std::size_t>(column_start[e.dof]++)] = e;
  // ... then a stable counting sort by row: columns come out sorted within each row.
  const Index m = num_rows();
  H.resize(m, n);
  H.resizeNonZeros(kept);
  int* outer = H.outerIndexPtr();
  int* inner = H.innerIndexPtr();
  double* values = H.valuePtr();
  for (const Entry& e : by_column) ++outer[e.row + 1];
  for (Index r = 0; r < m; ++r) outer[r + 1] += outer[r];
  std::vector<int> next(outer, outer + m);
  for (const Entry& e : by_column) {
    const int k = next[static_cast<std::size_t>(e.row)]++;
    inner[k] = e.dof;
    values[k] = e.value;
  }
  // Sum duplicates, which are adjacent now, compacting in place.
  int write = 0;
  int begin = 0;
  for (Index r = 0; r < m; ++r) {
    const int end = outer[r + 1];
    const int row_start = write;
    for (int k = begin; k < end; ++k) {
      if (write > row_start && inner[write - 1] == inner[k]) {
        values[write - 1] += values[k];
      } else {
        inner[write] = inner[k];
        values[write] = values[k];
        ++write;
      }
    }
    outer[r] = row_start;
    begin = end;
  }
  outer[m] = write;
  H.resizeNonZeros(write);
}

SparseRowMatrix ConstraintRows::jacobian(int body, const std::vector<bool>& fixed) const {
  SparseRowMatrix H;
  jacobian(body, fixed, H);
  return H;
}

Eigen::VectorXd ConstraintRows::delta() const {
  return Eigen::Map<const Eigen::VectorXd>(delta_.data(), num_rows());
}

}  // namespace softinv
