#pragma once
/// @file simulation.hpp
/// The control loop of the paper, one time step as data flows (see DESIGN.md): assemble; factorise; free
/// motion; detect contacts at the free positions (or at the step's start: Scene::contact_detection); build the rows and δ_free; W = h² Σ_b H_b A_b⁻¹ H_bᵀ with
/// the chosen backend; solve the QPCC (warm-started from the previous step); correct x = x_free +
/// h² A⁻¹ Hᵀ λ; apply the stiffness changes. Every phase is timed.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/collision_surface.hpp"
#include "core/compliance_backend.hpp"
#include "core/constraint_rows.hpp"
#include "core/contact_frame.hpp"
#include "core/scene.hpp"
#include "solvers/qpcc_problem.hpp"
#include "solvers/qpcc_result.hpp"
#include "solvers/qpcc_settings.hpp"
#include "solvers/qpcc_solver.hpp"
#include "solvers/qpcc_workspace.hpp"

namespace softinv {

/// Wall time of each phase of one step, ms.
struct PhaseTimes {
  double assembly = 0, factorization = 0, free_motion = 0, collision = 0, rows = 0, compliance = 0, qpcc = 0,
         correction = 0, step = 0;
};

/// Where the correction λ of a step came from. The loop never applies a QPCC point whose status is not
/// solved or local_optimum_at_pivot_limit (such a point may violate its own piece: e.g. tangential
/// forces with λn = 0, which launch the body); it falls back instead, in this order.
enum class CorrectionSource : std::uint8_t {
  qpcc,  ///< the QPCC's point
  /// fallback of an infeasible QPCC with a minimum total normal force: the same QPCC without it (actuation
  /// free), e.g. while the contacts of a grasp are not yet closed
  qpcc_without_min_normal_force,
  /// fallback: actuation held (held_actuation()), the contacts by the same QPCC solver on λc alone (without
  /// the minimum total normal force)
  held_actuation_contacts,
  /// friction variant only, where held_actuation_contacts failed: the same with the paper's sticking contacts
  /// (no cone), whose contacts-only problem the pyramid's linearisation can leave without a feasible mode
  held_actuation_sticking,
  held_actuation_free,  ///< last resort: actuation held, no contact force (contacts may stay penetrating this
                        ///< step)
};

/// "qpcc", "qpcc_without_min_normal_force", "held_actuation_contacts", "held_actuation_free".
const char* to_string(CorrectionSource source);

/// What one step did.
struct StepRecord {
  int step = 0;
  double time = 0.0;  ///< s, at the end of the step
  PhaseTimes ms;
  Index contacts = 0;         ///< detected contacts
  Index sticking = 0;         ///< sticking contacts in the solution
  Index sliding = 0;  ///< sliding contacts in the solution (ControlSettings::friction_coefficient only)
  Index constraint_rows = 0;  ///< m
  qpcc::Status status = qpcc::Status::solved;  ///< the QPCC's status (before any fallback)
  CorrectionSource correction = CorrectionSource::qpcc;  ///< where the applied λ came from
  qpcc::Status fallback_status = qpcc::Status::solved;   ///< the contacts-only QPCC's status, when it ran
  int pivots = 0;
  int qp_iterations = 0;
  Eigen::VectorXd actuation;       ///< (na) λa: cable tension mN, pressure kPa, ΔE kPa, fingertip force mN
  Eigen::VectorXd actuator_values; ///< (na) δa after the step (cable shortening mm, volume growth mm³, E, position)
  std::vector<Vec3> effector_positions;  ///< after the step, mm
  std::vector<Vec3> effector_targets;    ///< the targets of the step, mm
  double normal_force_sum = 0.0;         ///< Σ λn over sticking and sliding contacts, mN
  std::vector<qpcc::ReleaseEvent> releases;
  /// Actuators whose course limit was relaxed this step (outside it by more than a step's change:
  /// displacement_bounds()), the paper's notice to the user (Sec. III-C)
  Index course_recoveries = 0;
};

/// Creates the compliance backend of a body of `num_dofs` DoFs.
using BackendFactory = std::function<std::unique_ptr<ComplianceBackend>(Index num_dofs)>;

class Simulation {
 public:
  /// @param[in] scene    stepped in place; must outlive the simulation
  /// @param[in] backend  backend factory, called once per body
  /// @param[in] solver   the QPCC variant (pivoting, enumerate); must outlive the simulation
  Simulation(Scene& scene, const BackendFactory& backend, const qpcc::Solver& solver,
             qpcc::Settings settings = {});

  /// One time step. Throws NumericalError naming the step and the quantity on a NaN.
  StepRecord step();

  /// Writes the QPCC of step `step` (1-based) to `path` in the softinv-qpcc-1 format.
  void dump_qpcc_at(int step, std::string path);

  [[nodiscard]] int steps_done() const { return step_; }
  [[nodiscard]] const std::string& backend_name() const { return backend_name_; }
  [[nodiscard]] const ContactList& contacts() const { return tracker_.previous(); }
  [[nodiscard]] const qpcc::Problem& last_problem() const { return problem_; }

 private:
  void assemble_phase(StepRecord& r);
  void free_motion_phase(StepRecord& r);
  void collision_phase(StepRecord& r);
  void rows_phase(StepRecord& r);
  void compliance_phase(StepRecord& r);
  void qpcc_phase(StepRecord& r);
  void correction_phase(StepRecord& r);
  void record_phase(StepRecord& r);
  void fill_problem(StepRecord& r);
  void fall_back(StepRecord& r);
  bool solve_without_min_normal_force(StepRecord& r);
  [[nodiscard]] Eigen::VectorXd held_actuation() const;
  void check_finite(const Eigen::VectorXd& v, const std::string& what, int body) const;
  [[nodiscard]] const SparseMatrix& system_matrix(int body) const;
  [[nodiscard]] const Eigen::VectorXd& free_rhs(int body) const;
  [[nodiscard]] const std::vector<bool>& fixed_dofs(int body) const;
  Eigen::VectorXd& x_of(int body);
  Eigen::VectorXd& v_of(int body);

  Scene& scene_;
  const qpcc::Solver& solver_;
  qpcc::Settings settings_;
  qpcc::Workspace workspace_;
  qpcc::Problem problem_;
  qpcc::Result result_;
  // The fallback of a failed QPCC: its problem (actuation fixed), workspace, result; the λ applied.
  qpcc::Problem fallback_problem_;
  qpcc::Workspace fallback_workspace_;
  qpcc::Result fallback_result_;
  const qpcc::Result* applied_ = &result_;
  Eigen::VectorXd applied_actuation_;  // (na) λa applied by the previous step (zero before the first)
  std::vector<std::unique_ptr<ComplianceBackend>> backends_;
  std::string backend_name_;
  std::vector<Eigen::VectorXd> x_free_, v_free_;
  std::vector<SparseRowMatrix> H_;
  ConstraintRows rows_;
  std::vector<CollisionSurface> sphere_surfaces_, mesh_surfaces_;  // per contact model, refitted each step
  ContactList contacts_;
  ContactTracker tracker_;
  std::vector<double> previous_values_;  // actuator values at the end of the previous step
  Eigen::MatrixXd W_;
  std::vector<Eigen::MatrixXd> W_body_;  // each body's H A⁻¹ Hᵀ, computed in parallel
  std::vector<Eigen::VectorXd> dv_;      // each body's free-motion velocity change
  Index n_effector_rows_ = 0;
  int step_ = 0;
  int dump_step_ = -1;
  std::string dump_path_;
};

}  // namespace softinv
