#pragma once
/// @file qpcc_checks.hpp
/// The QPCC's constraints checked at a result, shared by the solver tests.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "solvers/qpcc_problem.hpp"
#include "solvers/qpcc_result.hpp"

namespace softinv::qpcc::testing {

// The QPs work to 1e-9 relative tolerances on O(1) data; 1e-6 leaves room for the conditioning of W.
inline constexpr double kFeasTol = 1e-6;

/// The unit sliding direction d of contact i in its (t1, t2) frame, as the friction variant defines it
/// (qpcc_problem.hpp): along Problem::friction_slip, else the free slip; t1 where that slip is zero.
inline Eigen::Vector2d slip_direction(const Problem& p, Index i) {
  const Index c0 = p.n_effector_rows + p.n_actuators;
  const auto reference = [&](Index k) -> Eigen::Vector2d {
    return p.friction_slip.size() ? p.friction_slip.segment<2>(2 * k)
                                  : p.delta_free.segment<2>(c0 + 3 * k + 1);
  };
  double largest = 0.0;
  for (Index k = 0; k < p.n_contacts; ++k) largest = std::max(largest, reference(k).norm());
  const Eigen::Vector2d slip = reference(i);
  return slip.norm() > 1e-12 * largest && slip.norm() > 0 ? Eigen::Vector2d(slip.normalized())
                                                          : Eigen::Vector2d(1, 0);
}

/// With friction: a sticking contact's force in the pyramid |λd| ≤ μ λn, |λe| ≤ μ λn; a sliding one's
/// δn = 0, λd = −μ λn, λe = 0, δd ≥ 0 (forward) or λd = +μ λn, δd ≤ 0 (back).
inline void expect_friction_mode(const Problem& p, const Result& r, Index i, double ls, double ds,
                                 const std::string& where) {
  const Index na = p.n_actuators, c0 = p.n_effector_rows + na;
  const double mu = *p.friction_coefficient;
  const Eigen::Vector2d d = slip_direction(p, i), e(-d.y(), d.x());
  const double ln = r.lambda[na + 3 * i];
  const Eigen::Vector2d lt = r.lambda.segment<2>(na + 3 * i + 1), dt = r.delta.segment<2>(c0 + 3 * i + 1);
  if (r.sticking[static_cast<std::size_t>(i)] == kSticking) {
    EXPECT_LT(std::abs(d.dot(lt)), mu * ln + kFeasTol * ls)
        << where << " contact " << i << " outside the pyramid";
    EXPECT_LT(std::abs(e.dot(lt)), mu * ln + kFeasTol * ls)
        << where << " contact " << i << " outside the pyramid";
  } else {
    const double sign = r.sticking[static_cast<std::size_t>(i)] == kSliding ? 1.0 : -1.0;
    EXPECT_NEAR(d.dot(lt), -sign * mu * ln, kFeasTol * ls) << where << " contact " << i << " sliding";
    EXPECT_NEAR(e.dot(lt), 0.0, kFeasTol * ls) << where << " contact " << i << " sliding";
    EXPECT_GT(sign * d.dot(dt), -kFeasTol * ds)
        << where << " contact " << i << " slides against its friction";
  }
}

/// The QPCC's constraints at the result: contact modes (with the friction variant's), actuator bounds,
/// the total normal force.
inline void expect_feasible(const Problem& p, const Result& r, const std::string& where) {
  const Index ne = p.n_effector_rows, na = p.n_actuators, c0 = ne + na;
  ASSERT_EQ(r.lambda.size(), p.n_variables()) << where;
  ASSERT_TRUE(r.lambda.allFinite()) << where;
  const double ls = 1.0 + r.lambda.lpNorm<Eigen::Infinity>(), ds = 1.0 + r.delta.lpNorm<Eigen::Infinity>();
  for (Index i = 0; i < p.n_contacts; ++i) {
    const auto lam = r.lambda.segment<3>(na + 3 * i);
    const auto del = r.delta.segment<3>(c0 + 3 * i);
    const std::uint8_t mode = r.sticking[static_cast<std::size_t>(i)];
    ASSERT_TRUE(mode == kInactive || mode == kSticking ||
                ((mode == kSliding || mode == kSlidingBack) && p.has_friction()))
        << where;
    if (mode == kSticking) {
      EXPECT_GT(lam[0], -kFeasTol * ls) << where << " contact " << i;
      EXPECT_LT(del.lpNorm<Eigen::Infinity>(), kFeasTol * ds) << where << " contact " << i;
    } else if (mode == kSliding || mode == kSlidingBack) {
      EXPECT_GT(lam[0], -kFeasTol * ls) << where << " contact " << i;
      EXPECT_LT(std::abs(del[0]), kFeasTol * ds) << where << " contact " << i;
    } else {
      EXPECT_EQ(lam.lpNorm<Eigen::Infinity>(), 0.0) << where << " contact " << i;
      EXPECT_GT(del[0], -kFeasTol * ds) << where << " contact " << i;
    }
    if (mode != kInactive && p.has_friction()) expect_friction_mode(p, r, i, ls, ds, where);
    EXPECT_LT(std::abs(lam[0] * del[0]), kFeasTol * ls * ds) << where << " contact " << i;
  }
  for (Index a = 0; a < na && !p.actuators.empty(); ++a) {
    const auto& l = p.actuators[static_cast<std::size_t>(a)];
    bool released = false;
    for (const auto& e : r.releases) released = released || e.actuator == a;
    if (l.force_min) {
      EXPECT_GT(r.lambda[a], *l.force_min - kFeasTol * ls) << where;
    }
    if (l.force_max) {
      EXPECT_LT(r.lambda[a], *l.force_max + kFeasTol * ls) << where;
    }
    if (l.disp_min && !released) {
      EXPECT_GT(r.delta[ne + a], *l.disp_min - kFeasTol * ds) << where;
    }
    if (l.disp_max && !released) {
      EXPECT_LT(r.delta[ne + a], *l.disp_max + kFeasTol * ds) << where;
    }
  }
}

}  // namespace softinv::qpcc::testing
