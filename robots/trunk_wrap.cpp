#include "robots/trunk_wrap.hpp"

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <utility>

#include "core/constraint_rows.hpp"
#include "core/errors.hpp"
#include "core/point_embedding.hpp"

namespace softinv::robots {

namespace {

/// The nodes of q1 − q0 (q1 = p1, q0 = p0 or a fixed point) with their net weights: at most 8.
struct SegmentNodes {
  std::array<std::pair<Index, double>, 8> c{};
  int n = 0;
  void add(const BodyPoint& p, double sign) {
    for (int a = 0; a < 4; ++a) {
      if (p.nodes[a] < 0) continue;
      int k = 0;
      while (k < n && c[k].first != p.nodes[a]) ++k;
      if (k == n) c[n++] = {p.nodes[a], 0.0};
      c[k].second += sign * p.weights[a];
    }
  }
};

/// K += the Hessian of T L(x): per segment T/ℓ (I − u uᵀ) spread over its nodes' net weights.
void add_cable_hessian(const CableActuator& cable, const Eigen::VectorXd& x, double tension,
                       SparseMatrix& K) {
  std::vector<Eigen::Triplet<double>> triplets;
  const auto& pts = cable.points();
  const std::vector<Eigen::VectorXd> xs{x};  // point_position's one-body argument
  for (std::size_t j = 0; j < pts.size(); ++j) {
    const Vec3 q1 = point_position(pts[j], xs);
    const Vec3 q0 = j == 0 ? cable.pull_point().value_or(q1) : point_position(pts[j - 1], xs);
    const double len = (q1 - q0).norm();
    if (len < 1e-9) continue;
    const Vec3 u = (q1 - q0) / len;
    const Eigen::Matrix3d G = tension / len * (Eigen::Matrix3d::Identity() - u * u.transpose());
    SegmentNodes s;
    s.add(pts[j], 1.0);
    if (j > 0) s.add(pts[j - 1], -1.0);
    for (int k = 0; k < s.n; ++k) {
      for (int l = 0; l < s.n; ++l) {
        const double w = s.c[k].second * s.c[l].second;
        for (int r = 0; r < 3; ++r) {
          for (int q = 0; q < 3; ++q)
            triplets.emplace_back(3 * s.c[k].first + r, 3 * s.c[l].first + q, w * G(r, q));
        }
      }
    }
  }
  SparseMatrix C(K.rows(), K.cols());
  C.setFromTriplets(triplets.begin(), triplets.end());
  K += C;
}

/// Depth of node i inside the cylinder, and the outward radial unit vector within the plane.
double depth(const Eigen::VectorXd& x, Index i, int lat, const Eigen::Vector2d& centre, double radius,
             Vec3& normal) {
  const double dl = x[3 * i + lat] - centre.x(), dz = x[3 * i + 2] - centre.y();
  const double r = std::hypot(dl, dz);
  normal = Vec3::Zero();
  normal[lat] = r > 0.0 ? dl / r : 1.0;
  normal[2] = r > 0.0 ? dz / r : 0.0;
  return radius - r;
}

StaticSettings statics_of(const WrapSettings& s) {
  StaticSettings statics;
  statics.load_steps = s.load_steps;
  statics.tolerance = s.tolerance;
  statics.max_iterations = s.max_iterations;
  return statics;
}

}  // namespace

int lateral_axis(CurlPlane plane) { return plane == CurlPlane::XZ ? 0 : 1; }

ExtraField cable_tension_field(const CableActuator& cable, Index dofs, double tension) {
  if (!(tension >= 0.0) || !std::isfinite(tension)) {
    throw InvalidArgument("cable_tension_field: expected a finite tension >= 0 mN, got " +
                          std::to_string(tension));
  }
  const CableActuator* c = &cable;
  ExtraField f;
  f.energy = [c, tension](const Eigen::VectorXd& x, double load) { return -load * tension * c->value({x}); };
  f.add_force = [c, dofs, tension](const Eigen::VectorXd& x, double load, Eigen::VectorXd& out) {
    ConstraintRows rows({dofs});
    c->add_rows({x}, rows);
    out += load * tension * Eigen::VectorXd(rows.jacobian(0).row(0).transpose());
  };
  f.add_stiffness = [c, tension](const Eigen::VectorXd& x, double load, SparseMatrix& K) {
    if (load * tension > 0.0) add_cable_hessian(*c, x, load * tension, K);
  };
  return f;
}

ExtraField cylinder_penalty_field(CurlPlane plane, const Eigen::Vector2d& centre, double radius,
                                  double penalty) {
  if (!(radius > 0.0) || !(penalty > 0.0)) {
    throw InvalidArgument("cylinder_penalty_field: expected radius and penalty > 0, got " +
                          std::to_string(radius) + " mm and " + std::to_string(penalty) + " mN/mm");
  }
  const int lat = lateral_axis(plane);
  ExtraField f;
  f.energy = [=](const Eigen::VectorXd& x, double /*load*/) {
    double e = 0.0;
    Vec3 n;
    for (Index i = 0; i < x.size() / 3; ++i) {
      const double d = depth(x, i, lat, centre, radius, n);
      if (d > 0.0) e += 0.5 * penalty * d * d;
    }
    return e;
  };
  f.add_force = [=](const Eigen::VectorXd& x, double /*load*/, Eigen::VectorXd& out) {
    Vec3 n;
    for (Index i = 0; i < x.size() / 3; ++i) {
      const double d = depth(x, i, lat, centre, radius, n);
      if (d > 0.0) out.segment<3>(3 * i) += penalty * d * n;
    }
  };
  // The penalty's Gauss-Newton part k n nᵀ (its curvature term, of the order k d / r, is left out: PSD).
  f.add_stiffness = [=](const Eigen::VectorXd& x, double /*load*/, SparseMatrix& K) {
    Vec3 n;
    for (Index i = 0; i < x.size() / 3; ++i) {
      if (depth(x, i, lat, centre, radius, n) <= 0.0) continue;
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) K.coeffRef(3 * i + a, 3 * i + b) += penalty * n[a] * n[b];
      }
    }
  };
  return f;
}

ExtraField sum_of(ExtraField a, ExtraField b) {
  auto pa = std::make_shared<ExtraField>(std::move(a));
  auto pb = std::make_shared<ExtraField>(std::move(b));
  ExtraField f;
  f.energy = [pa, pb](const Eigen::VectorXd& x, double load) {
    return pa->energy(x, load) + pb->energy(x, load);
  };
  f.add_force = [pa, pb](const Eigen::VectorXd& x, double load, Eigen::VectorXd& out) {
    pa->add_force(x, load, out);
    pb->add_force(x, load, out);
  };
  f.add_stiffness = [pa, pb](const Eigen::VectorXd& x, double load, SparseMatrix& K) {
    pa->add_stiffness(x, load, K);
    pb->add_stiffness(x, load, K);
  };
  return f;
}

Eigen::Vector2d free_curl_centre(DeformableBody& trunk, const CableActuator& cable, double tension,
                                 CurlPlane plane, double from_z) {
  const ExtraField pull = cable_tension_field(cable, trunk.num_dofs(), tension);
  StaticSettings statics;
  statics.load_steps = 20;
  statics.tolerance = 1e-6;
  const Eigen::VectorXd rest = trunk.x;
  const StaticResult r = solve_static(trunk, pull, statics);
  const Eigen::VectorXd curled = trunk.x;
  trunk.x = rest;
  trunk.v.setZero();
  if (r.status != StaticStatus::Converged) {
    throw NumericalError("free_curl_centre: the trunk's static curl did not converge (residual " +
                         std::to_string(r.residual) + ")");
  }
  const int lat = lateral_axis(plane);
  const Eigen::MatrixX3d& V = trunk.mesh().V;
  std::vector<Eigen::Vector2d> slices;
  const double z_max = V.col(2).maxCoeff();
  for (int k = 0; from_z + 5.0 * k < z_max; ++k) {
    const double z = from_z + 5.0 * k;
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    int count = 0;
    for (Index i = 0; i < V.rows(); ++i) {
      if (V(i, 2) < z || V(i, 2) >= z + 5.0) continue;
      c += Eigen::Vector2d(curled[3 * i + lat], curled[3 * i + 2]);
      ++count;
    }
    if (count > 0) slices.push_back(c / count);
  }
  if (slices.size() < 3) {
    throw InvalidArgument("free_curl_centre: expected at least 3 slices beyond rest z = " +
                          std::to_string(from_z) + " mm, got " + std::to_string(slices.size()));
  }
  // Kåsa: l² + z² + D l + E z + F = 0 in the least-squares sense; centre (−D/2, −E/2).
  Eigen::MatrixXd M(static_cast<Index>(slices.size()), 3);
  Eigen::VectorXd b(static_cast<Index>(slices.size()));
  for (std::size_t k = 0; k < slices.size(); ++k) {
    const Eigen::Vector2d& p = slices[k];
    M.row(static_cast<Index>(k)) << p.x(), p.y(), 1.0;
    b[static_cast<Index>(k)] = -p.squaredNorm();
  }
  const Eigen::Vector3d d = M.colPivHouseholderQr().solve(b);
  return {-0.5 * d[0], -0.5 * d[1]};
}

WrapResult wrap_around_cylinder(DeformableBody& trunk, const CableActuator& cable, CurlPlane plane,
                                const Eigen::Vector2d& centre, double radius, const WrapSettings& settings) {
  if (!(settings.tension > 0.0)) {
    throw InvalidArgument("wrap_around_cylinder: expected a tension > 0 mN, got " +
                          std::to_string(settings.tension));
  }
  const ExtraField field = sum_of(cable_tension_field(cable, trunk.num_dofs(), settings.tension),
                                  cylinder_penalty_field(plane, centre, radius, settings.penalty));
  WrapResult result;
  result.statics = solve_static(trunk, field, statics_of(settings));
  const int lat = lateral_axis(plane), axial = 1 - lat;
  Vec3 n;
  for (Index i = 0; i < trunk.mesh().num_nodes(); ++i) {
    const double d = depth(trunk.x, i, lat, centre, radius, n);
    if (d <= 0.0) continue;
    ++result.contact_nodes;
    result.max_penetration = std::max(result.max_penetration, d);
    result.axial_mean += trunk.x[3 * i + axial];
  }
  if (result.contact_nodes > 0) result.axial_mean /= static_cast<double>(result.contact_nodes);
  return result;
}

}  // namespace softinv::robots
