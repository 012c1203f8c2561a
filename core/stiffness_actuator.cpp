/// @file stiffness_actuator.cpp
#include "core/stiffness_actuator.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace softinv {

StiffnessActuator::StiffnessActuator(int body, const ElasticForce& elastic, int region, const StiffnessLimits& limits)
    : body_(body), elastic_(&elastic), region_(region), limits_(limits) {
  const std::string what = "StiffnessActuator (body " + std::to_string(body) + ", region " + std::to_string(region) + ")";
  if (body < 0) throw InvalidArgument(what + ": expected a body index ≥ 0, got " + std::to_string(body));
  const TetMesh& mesh = elastic.mesh();
  std::vector<char> in_region(static_cast<std::size_t>(mesh.num_nodes()), 0);
  for (Index e = 0; e < mesh.num_tets(); ++e) {
    if (mesh.region[e] != region) continue;
    if (first_tet_ < 0) first_tet_ = e;
    for (int i = 0; i < 4; ++i) in_region[static_cast<std::size_t>(mesh.T(e, i))] = 1;
  }
  if (first_tet_ < 0) throw InvalidArgument(what + ": expected a region with tetrahedra, got none in region " + std::to_string(region));
  for (Index v = 0; v < mesh.num_nodes(); ++v)
    if (in_region[static_cast<std::size_t>(v)])
      for (int k = 0; k < 3; ++k) dofs_.push_back(3 * v + k);
  if (!(limits.young_min >= 0.0) || !(limits.young_min <= limits.young_max) || !(limits.max_relative_change > 0.0)) {
    throw InvalidArgument(what + ": expected 0 ≤ young_min ≤ young_max and max_relative_change > 0, got " +
                          std::to_string(limits.young_min) + ", " + std::to_string(limits.young_max) + ", " +
                          std::to_string(limits.max_relative_change));
  }
  const double E = young();
  if (E < limits.young_min || E > limits.young_max) {
    throw InvalidArgument(what + ": expected the current modulus in [young_min, young_max] = [" +
                          std::to_string(limits.young_min) + ", " + std::to_string(limits.young_max) + "], got " +
                          std::to_string(E));
  }
}

double StiffnessActuator::young() const { return elastic_->young()[first_tet_]; }

ActuatorLimits StiffnessActuator::limits() const {
  const double E = young();
  ActuatorLimits out;
  out.force_min = std::max(limits_.young_min - E, -limits_.max_relative_change * E);
  out.force_max = std::min(limits_.young_max - E, limits_.max_relative_change * E);
  return out;
}

void StiffnessActuator::add_rows(const std::vector<Eigen::VectorXd>& x, ConstraintRows& rows) const {
  if (body_ >= static_cast<int>(x.size()) || x[static_cast<std::size_t>(body_)].size() != elastic_->mesh().num_dofs()) {
    throw InvalidArgument("StiffnessActuator::add_rows: expected " + std::to_string(elastic_->mesh().num_dofs()) +
                          " DoFs for body " + std::to_string(body_) + ", got " +
                          (body_ < static_cast<int>(x.size()) ? std::to_string(x[static_cast<std::size_t>(body_)].size())
                                                             : std::string("no such body")));
  }
  Eigen::VectorXd g = Eigen::VectorXd::Zero(elastic_->mesh().num_dofs());
  elastic_->add_region_force_per_unit_young(region_, x[static_cast<std::size_t>(body_)], g);
  const Index row = rows.add_row(0.0);
  for (const Index dof : dofs_) rows.add_entry(row, body_, dof, g[dof]);
}

void StiffnessActuator::apply(double lambda, ElasticForce& elastic) const {
  if (&elastic != elastic_) {
    throw InvalidArgument("StiffnessActuator::apply: expected the ElasticForce the actuator was built with");
  }
  elastic.set_region_young(region_, young() + lambda);
}

}  // namespace softinv
