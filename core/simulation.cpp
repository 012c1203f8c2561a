#include "core/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <optional>
#include <cmath>
#include <exception>

#include "core/collision_mesh.hpp"
#include "core/collision_surface.hpp"
#include "core/contact_rows.hpp"
#include "core/point_embedding.hpp"
#include "core/errors.hpp"
#include "solvers/qpcc_json.hpp"

namespace softinv {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::optional<double> finite_or_none(double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; }

/// Runs f(b) for every body b < nb, the bodies in parallel (one OpenMP thread each; nested regions inside a
/// backend then run serially) when there are several. Every body finishes; the first body's exception, in
/// body order, is rethrown on the calling thread. Results stay per body, so they do not depend on the
/// threads. One body runs on the calling thread outside any region: a parallel region inside an inactive one
/// (`if` false) gets a nested team of its own threads, which then competed for the cores with the top-level
/// team's still-spinning ones (the circular robot's factorisation in a team of two: 4.5 ms per step, 1.1 ms
/// without).
template <class F>
void for_each_body(int nb, const F& f) {
  if (nb == 1) {
    f(0);
    return;
  }
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(nb));
#pragma omp parallel for schedule(dynamic, 1)
  for (int b = 0; b < nb; ++b) {
    try {
      f(b);
    } catch (...) {
      errors[static_cast<std::size_t>(b)] = std::current_exception();
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

/// Runs the bodies' assembly: side by side (for_each_body) when there are at least as many bodies as threads,
/// else one body after the other, each with the whole team for its own parallel loops (rotations, stiffness,
/// values). Side by side, a body's loops run on its one thread (nested regions are inactive): with fewer
/// bodies than threads most cores idled, and the assembly, not the GPU, set the step of large meshes (the
/// 16x trunk and cup on a 16-core host: 209 of 262 ms, 2 of 16 threads busy). Either way each body's
/// values are the same (its loops sum in a fixed order), only the time differs.
template <class F>
void assemble_bodies(int nd, const F& assemble) {
  if (nd >= omp_get_max_threads()) {
    for_each_body(nd, assemble);
    return;
  }
  for (int b = 0; b < nd; ++b) assemble(b);
}

/// A status whose point satisfies its piece (finish_result downgrades any other to numerical_failure).
bool applicable(qpcc::Status s) { return s == qpcc::Status::solved || s == qpcc::Status::local_optimum_at_pivot_limit; }

ActuatorLimits limits_of(const Actuator& a) {
  return std::visit([](const auto& act) { return ActuatorLimits(act.limits()); }, a);
}

}  // namespace

const char* to_string(CorrectionSource source) {
  switch (source) {
    case CorrectionSource::qpcc: return "qpcc";
    case CorrectionSource::qpcc_without_min_normal_force:
      return "qpcc_without_min_normal_force";
    case CorrectionSource::held_actuation_contacts: return "held_actuation_contacts";
    case CorrectionSource::held_actuation_sticking:
      return "held_actuation_sticking";
    case CorrectionSource::held_actuation_free: return "held_actuation_free";
  }
  return "unknown";
}

Simulation::Simulation(Scene& scene, const BackendFactory& backend, const qpcc::Solver& solver, qpcc::Settings settings)
    : scene_(scene), solver_(solver), settings_(std::move(settings)) {
  if (!(scene.dt > 0.0)) throw InvalidArgument("Simulation: expected dt > 0, got " + std::to_string(scene.dt));
  std::vector<Index> dofs;
  for (int b = 0; b < scene_.num_bodies(); ++b) {
    if (scene_.is_rigid(b)) {
      scene_.rigid_points[static_cast<std::size_t>(b) - scene_.deformables.size()].assemble(scene_.dt);
    } else {
      scene_.deformables[static_cast<std::size_t>(b)]->assemble(scene_.dt);
    }
    backends_.push_back(backend(x_of(b).size()));
    backends_.back()->analyze(system_matrix(b));
    dofs.push_back(x_of(b).size());
  }
  backend_name_ = backends_.empty() ? "none" : backends_.front()->name();
  // Collision surfaces and their trees are built once here and refitted each step.
  for (const auto& m : scene_.sphere_contacts) {
    sphere_surfaces_.emplace_back(m.surface_body, scene_.deformables[static_cast<std::size_t>(m.surface_body)]->mesh().surface,
                                  x_of(m.surface_body));
  }
  for (const auto& m : scene_.mesh_contacts) {
    mesh_surfaces_.emplace_back(m.body_b, scene_.deformables[static_cast<std::size_t>(m.body_b)]->mesh().surface,
                                x_of(m.body_b));
  }
  rows_.reset(dofs);
  H_.resize(dofs.size());
  const auto x = scene_.positions();
  for (const auto& a : scene_.actuators) {
    previous_values_.push_back(std::visit([&](const auto& act) { return act.value(x); }, a));
  }
  applied_actuation_.setZero(static_cast<Index>(scene_.actuators.size()));
}

const SparseMatrix& Simulation::system_matrix(int b) const {
  return scene_.is_rigid(b) ? scene_.rigid_points[static_cast<std::size_t>(b) - scene_.deformables.size()].system_matrix()
                            : scene_.deformables[static_cast<std::size_t>(b)]->system_matrix();
}
const Eigen::VectorXd& Simulation::free_rhs(int b) const {
  return scene_.is_rigid(b) ? scene_.rigid_points[static_cast<std::size_t>(b) - scene_.deformables.size()].free_rhs()
                            : scene_.deformables[static_cast<std::size_t>(b)]->free_rhs();
}
const std::vector<bool>& Simulation::fixed_dofs(int b) const {
  return scene_.is_rigid(b) ? scene_.rigid_points[static_cast<std::size_t>(b) - scene_.deformables.size()].fixed_dofs()
                            : scene_.deformables[static_cast<std::size_t>(b)]->fixed_dofs();
}
Eigen::VectorXd& Simulation::x_of(int b) {
  return scene_.is_rigid(b) ? scene_.rigid_points[static_cast<std::size_t>(b) - scene_.deformables.size()].x
                            : scene_.deformables[static_cast<std::size_t>(b)]->x;
}
Eigen::VectorXd& Simulation::v_of(int b) {
  return scene_.is_rigid(b) ? scene_.rigid_points[static_cast<std::size_t>(b) - scene_.deformables.size()].v
                            : scene_.deformables[static_cast<std::size_t>(b)]->v;
}

void Simulation::check_finite(const Eigen::VectorXd& v, const std::string& what, int body) const {
  for (Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw NumericalError("step " + std::to_string(step_) + ": non-finite " + what + " of body " +
                           std::to_string(body) + " at DoF " + std::to_string(i));
    }
  }
}

void Simulation::dump_qpcc_at(int step, std::string path) {
  dump_step_ = step;
  dump_path_ = std::move(path);
}

StepRecord Simulation::step() {
  const auto t0 = Clock::now();
  ++step_;
  StepRecord r;
  r.step = step_;
  r.time = step_ * scene_.dt;
  assemble_phase(r);
  free_motion_phase(r);
  collision_phase(r);
  rows_phase(r);
  compliance_phase(r);
  qpcc_phase(r);
  correction_phase(r);
  record_phase(r);
  r.ms.step = ms_since(t0);
  return r;
}

void Simulation::assemble_phase(StepRecord& r) {
  const auto t0 = Clock::now();
  const int nd = static_cast<int>(scene_.deformables.size());
  assemble_bodies(nd, [&](int b) { scene_.deformables[static_cast<std::size_t>(b)]->assemble(scene_.dt); });
  for (auto& point : scene_.rigid_points) point.assemble(scene_.dt);
  r.ms.assembly = ms_since(t0);
}

void Simulation::free_motion_phase(StepRecord& r) {
  const int nb = scene_.num_bodies();
  const auto nbs = static_cast<std::size_t>(nb);
  x_free_.resize(nbs);
  v_free_.resize(nbs);
  dv_.resize(nbs);
  auto t0 = Clock::now();
  for_each_body(nb, [&](int b) { backends_[static_cast<std::size_t>(b)]->factorize(system_matrix(b)); });
  r.ms.factorization += ms_since(t0);
  t0 = Clock::now();
  for_each_body(nb, [&](int b) {
    backends_[static_cast<std::size_t>(b)]->solve(free_rhs(b), dv_[static_cast<std::size_t>(b)]);
  });
  for (int b = 0; b < nb; ++b) {
    const auto i = static_cast<std::size_t>(b);
    check_finite(dv_[i], "free-motion velocity change", b);
    v_free_[i] = v_of(b) + dv_[i];
    x_free_[i] = x_of(b) + scene_.dt * v_free_[i];
  }
  r.ms.free_motion += ms_since(t0);
}

void Simulation::collision_phase(StepRecord& r) {
  const auto t0 = Clock::now();
  ContactList found;
  std::vector<Eigen::VectorXd> x_start;
  if (scene_.contact_detection == ContactDetection::StepStart) x_start = scene_.positions();
  const std::vector<Eigen::VectorXd>& xd = x_start.empty() ? x_free_ : x_start;
  for (const auto& m : scene_.plane_contacts) {
    auto c = plane_contacts(xd[static_cast<std::size_t>(m.body)], m.nodes, m.body, m.plane, scene_.proximity);
    found.insert(found.end(), c.begin(), c.end());
  }
  for (const auto& m : scene_.sphere_contacts) {
    CollisionSurface& surface = sphere_surfaces_[static_cast<std::size_t>(&m - scene_.sphere_contacts.data())];
    surface.update(xd[static_cast<std::size_t>(m.surface_body)]);
    const Eigen::VectorXd centre = m.sphere.body >= 0 ? xd[static_cast<std::size_t>(m.sphere.body)] : Eigen::VectorXd();
    auto c = m.sphere.body >= 0 ? sphere_contacts(surface, m.sphere, centre, scene_.proximity)
                                : sphere_contacts(surface, m.sphere, scene_.proximity);
    found.insert(found.end(), c.begin(), c.end());
  }
  for (const auto& m : scene_.mesh_contacts) {
    CollisionSurface& surface = mesh_surfaces_[static_cast<std::size_t>(&m - scene_.mesh_contacts.data())];
    surface.update(xd[static_cast<std::size_t>(m.body_b)]);
    auto c = mesh_contacts(xd[static_cast<std::size_t>(m.body_a)], m.nodes_a, m.body_a, surface, scene_.proximity);
    found.insert(found.end(), c.begin(), c.end());
  }
  contacts_ = tracker_.track(std::move(found));
  for (ContactPoint& c : contacts_) {
    c.gap_offset = c.gap - c.normal.dot(point_position(c.a, x_free_) - point_position(c.b, x_free_));
  }
  r.contacts = static_cast<Index>(contacts_.size());
  r.ms.collision = ms_since(t0);
}

void Simulation::rows_phase(StepRecord& r) {
  const auto t0 = Clock::now();
  rows_.clear();
  for (const auto& e : scene_.effectors) e.add_rows(x_free_, rows_);
  n_effector_rows_ = rows_.num_rows();
  for (const auto& a : scene_.actuators) std::visit([&](const auto& act) { act.add_rows(x_free_, rows_); }, a);
  // Tangential rows anchored at the start-of-step positions (SOFA's friction constraints): a sticking
  // contact also undoes the free motion's slip, so it holds against gravity on a slope.
  add_contact_rows(contacts_, x_free_, scene_.positions(), rows_);
  for (int b = 0; b < scene_.num_bodies(); ++b) rows_.jacobian(b, fixed_dofs(b), H_[static_cast<std::size_t>(b)]);
  r.constraint_rows = rows_.num_rows();
  r.ms.rows = ms_since(t0);
}

void Simulation::compliance_phase(StepRecord& r) {
  const auto t0 = Clock::now();
  const Index m = rows_.num_rows();
  const int nb = scene_.num_bodies();
  W_.setZero(m, m);
  W_body_.resize(static_cast<std::size_t>(nb));
  for_each_body(nb, [&](int b) {
    const auto i = static_cast<std::size_t>(b);
    if (H_[i].nonZeros() > 0) backends_[i]->compliance(H_[i], W_body_[i]);
  });
  const double h2 = scene_.dt * scene_.dt;
  for (std::size_t i = 0; i < W_body_.size(); ++i)  // summed in body order: the same W whatever the threads
    if (H_[i].nonZeros() > 0) W_.noalias() += h2 * W_body_[i];
  r.ms.compliance = ms_since(t0);
}

void Simulation::fill_problem(StepRecord& r) {
  problem_.W = W_;
  problem_.delta_free = rows_.delta();
  problem_.n_effector_rows = n_effector_rows_;
  problem_.n_actuators = static_cast<Index>(scene_.actuators.size());
  problem_.n_contacts = static_cast<Index>(contacts_.size());
  problem_.effector_weights.resize(0);  // the effector rows carry their weights already (position_effector)
  problem_.actuators.clear();
  for (std::size_t i = 0; i < scene_.actuators.size(); ++i) {
    const ActuatorLimits L = limits_of(scene_.actuators[i]);
    const Bounds d = displacement_bounds(L, previous_values_[i]);
    if (course_recovery(L, previous_values_[i])) ++r.course_recoveries;
    problem_.actuators.push_back(
        {finite_or_none(L.force_min), finite_or_none(L.force_max), finite_or_none(d.lower), finite_or_none(d.upper)});
  }
  problem_.energy_weight = scene_.control.energy_weight;
  problem_.scale_energy_weight = scene_.control.scale_energy_weight;
  problem_.contact_energy_weight = scene_.control.contact_energy_weight;
  problem_.min_total_normal_force = contacts_.empty() ? std::nullopt : scene_.control.min_total_normal_force;
  problem_.friction_coefficient = scene_.control.friction_coefficient;
  problem_.friction_sliding = scene_.control.friction_sliding;
  problem_.friction_slip.resize(0);
  if (problem_.friction_coefficient && problem_.n_contacts > 0 &&
      applied_actuation_.size() == problem_.n_actuators) {
    // The slip that the free motion makes with the previous step's actuation sets the sliding directions.
    const Index na = problem_.n_actuators, c0 = n_effector_rows_ + na, nc = problem_.n_contacts;
    const Eigen::VectorXd slip = problem_.delta_free.segment(c0, 3 * nc) +
                                 W_.block(c0, n_effector_rows_, 3 * nc, na) * held_actuation();
    problem_.friction_slip.resize(2 * nc);
    for (Index i = 0; i < nc; ++i) problem_.friction_slip.segment<2>(2 * i) = slip.segment<2>(3 * i + 1);
  }
}

void Simulation::qpcc_phase(StepRecord& r) {
  const auto t0 = Clock::now();
  fill_problem(r);
  if (step_ == dump_step_) {
    std::optional<qpcc::WarmStart> warm;  // the replay starts where this step's solve started
    if (settings_.warm_start && workspace_.has_previous && workspace_.previous_lambda.size() == problem_.n_variables()) {
      warm = qpcc::WarmStart{workspace_.previous_lambda, workspace_.previous_sticking};
    }
    qpcc::write_problem_file(dump_path_, problem_, warm);
  }
  solver_.solve(problem_, settings_, workspace_, result_);
  r.status = result_.status;
  r.pivots = result_.pivots;
  r.qp_iterations = result_.qp_iterations;
  r.releases = result_.releases;
  applied_ = &result_;
  if (!applicable(result_.status) || !result_.lambda.allFinite()) fall_back(r);
  check_finite(applied_->lambda, "QPCC solution λ", -1);
  r.ms.qpcc = ms_since(t0);
}

Eigen::VectorXd Simulation::held_actuation() const {
  const Index na = problem_.n_actuators;
  Eigen::VectorXd held = applied_actuation_;
  for (Index i = 0; i < na; ++i) {
    const auto si = static_cast<std::size_t>(i);
    // A stiffness actuator's λ is a change ΔE applied each step: holding its state is λ = 0.
    if (std::holds_alternative<StiffnessActuator>(scene_.actuators[si])) held[i] = 0.0;
    const qpcc::ActuatorLimits& l = problem_.actuators[si];
    held[i] = std::clamp(held[i], l.force_min.value_or(-std::numeric_limits<double>::infinity()),
                         l.force_max.value_or(std::numeric_limits<double>::infinity()));
  }
  return held;
}

/// The QPCC failed. An infeasible one with a minimum total normal force is solved again without it (the
/// grasp's contacts may not be closed yet: a contact that opens in the free motion cannot carry that force);
/// where that fails too, or for any other failure, the actuators keep their state (held_actuation(): the
/// previous step's cable tensions, pressures and fingertip forces, no stiffness change, clamped to this
/// step's force bounds) and the contacts are solved by the same QPCC solver with the actuation fixed (its
/// displacement bounds dropped, as a displacement release does, and without the minimum total normal force, a
/// grasp objective that the contacts under a fixed actuation need not reach) from a Gauss-Seidel start at
/// that actuation; with friction, where that fails, again with the paper's sticking contacts. If that fails
/// too, the held actuation is applied with no contact force: the contacts may
/// stay penetrating this step (the next step's QPCC sees the deeper gap), which is safe where a force that
/// violates its piece is not.
bool Simulation::solve_without_min_normal_force(StepRecord& r) {
  if (!problem_.min_total_normal_force || result_.status != qpcc::Status::infeasible) return false;
  fallback_problem_ = problem_;
  fallback_problem_.min_total_normal_force = std::nullopt;
  qpcc::Settings s = settings_;
  s.warm_start = false;
  solver_.solve(fallback_problem_, s, fallback_workspace_, fallback_result_);
  r.fallback_status = fallback_result_.status;
  if (!applicable(fallback_result_.status) || !fallback_result_.lambda.allFinite()) return false;
  applied_ = &fallback_result_;
  r.correction = CorrectionSource::qpcc_without_min_normal_force;
  return true;
}

void Simulation::fall_back(StepRecord& r) {
  if (solve_without_min_normal_force(r)) return;
  const Eigen::VectorXd held = held_actuation();
  fallback_problem_ = problem_;
  fallback_problem_.min_total_normal_force = std::nullopt;
  for (std::size_t i = 0; i < fallback_problem_.actuators.size(); ++i) {
    qpcc::ActuatorLimits& l = fallback_problem_.actuators[i];
    l.force_min = l.force_max = held[static_cast<Index>(i)];
    l.disp_min = l.disp_max = std::nullopt;
  }
  qpcc::Settings s = settings_;
  s.initial_actuation = qpcc::InitialActuation::given;
  s.given_actuation = held;
  s.warm_start = false;
  solver_.solve(fallback_problem_, s, fallback_workspace_, fallback_result_);
  r.fallback_status = fallback_result_.status;
  applied_ = &fallback_result_;
  if (applicable(fallback_result_.status) && fallback_result_.lambda.allFinite()) {
    r.correction = CorrectionSource::held_actuation_contacts;
    return;
  }
  if (fallback_problem_.friction_coefficient) {
    fallback_problem_.friction_coefficient.reset();
    fallback_problem_.friction_slip.resize(0);
    solver_.solve(fallback_problem_, s, fallback_workspace_, fallback_result_);
    r.fallback_status = fallback_result_.status;
    if (applicable(fallback_result_.status) && fallback_result_.lambda.allFinite()) {
      r.correction = CorrectionSource::held_actuation_sticking;
      return;
    }
  }
  r.correction = CorrectionSource::held_actuation_free;
  fallback_result_.lambda.setZero(problem_.n_variables());
  fallback_result_.lambda.head(problem_.n_actuators) = held;
  fallback_result_.sticking.assign(static_cast<std::size_t>(problem_.n_contacts), 0);
}

void Simulation::correction_phase(StepRecord& r) {
  const auto t0 = Clock::now();
  const Index na = problem_.n_actuators;
  const Index m = rows_.num_rows();
  // λ over all rows: effector rows carry no force.
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(m);
  lambda.segment(n_effector_rows_, applied_->lambda.size()) = applied_->lambda;
  const double h2 = scene_.dt * scene_.dt;
  Eigen::VectorXd dx;
  for (int b = 0; b < scene_.num_bodies(); ++b) {
    Eigen::VectorXd& x = x_of(b);
    Eigen::VectorXd& v = v_of(b);
    x = x_free_[static_cast<std::size_t>(b)];
    v = v_free_[static_cast<std::size_t>(b)];
    if (H_[static_cast<std::size_t>(b)].nonZeros() > 0) {
      backends_[static_cast<std::size_t>(b)]->correct(H_[static_cast<std::size_t>(b)], lambda, dx);
      x += h2 * dx;
      v += scene_.dt * dx;
    }
    check_finite(x, "corrected position", b);
  }
  for (Index i = 0; i < na; ++i) {
    if (auto* s = std::get_if<StiffnessActuator>(&scene_.actuators[static_cast<std::size_t>(i)])) {
      s->apply(applied_->lambda[i], scene_.deformables[static_cast<std::size_t>(s->body())]->elastic());
    }
  }
  r.actuation = applied_->lambda.head(na);
  applied_actuation_ = r.actuation;
  r.ms.correction = ms_since(t0);
}

void Simulation::record_phase(StepRecord& r) {
  const auto x = scene_.positions();
  r.actuator_values.resize(static_cast<Index>(scene_.actuators.size()));
  for (std::size_t i = 0; i < scene_.actuators.size(); ++i) {
    r.actuator_values[static_cast<Index>(i)] = std::visit([&](const auto& a) { return a.value(x); }, scene_.actuators[i]);
  }
  for (const auto& e : scene_.effectors) {
    r.effector_positions.push_back(e.position(x));
    r.effector_targets.push_back(e.target());
  }
  for (std::size_t c = 0; c < applied_->sticking.size(); ++c) {
    if (applied_->sticking[c] != qpcc::kInactive) {
      ++(applied_->sticking[c] == qpcc::kSticking ? r.sticking : r.sliding);
      r.normal_force_sum += applied_->lambda[problem_.n_actuators + 3 * static_cast<Index>(c)];
    }
  }
  for (std::size_t i = 0; i < previous_values_.size(); ++i) previous_values_[i] = r.actuator_values[static_cast<Index>(i)];
}

}  // namespace softinv
