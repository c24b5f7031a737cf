#pragma once
/// @file
/// Integration of dx/dt = g(x, u) on the state-space manifold.
///
/// In chart coordinates the motion follows dy/dt = T^T g(psi(y), u); every
/// state is psi(y), so it lies on X to Newton's tolerance and never drifts.
/// When a state leaves its chart's validity region the integrator continues
/// in a neighbouring chart or a new one (the atlas grows). Steps may be
/// negative: the same code integrates backward in time.
///
/// Methods: the implicit trapezoidal rule (solved by a chord Newton method
/// with a finite-difference Jacobian in chart coordinates), classical RK4 in
/// chart coordinates (its stages taken in the ambient space, where they are
/// within O(h^2) of X, and the step's end y1 mapped onto X by psi: order 4
/// with one psi per step instead of four), projected RK4 (classical RK4 in
/// the ambient space, then
/// the state is moved back onto X: q by minimum-norm Newton on Phi, v by
/// orthogonal projection, b = 1/det(Phi_r); the atlas still grows along the
/// motion, for sampling), and, for comparisons only, plain ambient RK4 with
/// no projection at all (it drifts off X).

#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/manifold/atlas.hpp>

#include <functional>
#include <string>

namespace kinoatlas {

enum class IntegrationMethod { trapezoid, rk4, projected_rk4, ambient_rk4 };

const char* to_string(IntegrationMethod method);
/// "trapezoid" | "rk4" | "projected-rk4" | "ambient-rk4"; false when the name is unknown.
bool parse_integration_method(const std::string& name, IntegrationMethod& method);

struct IntegratorSettings {
  IntegrationMethod method = IntegrationMethod::rk4;
  double step = 0.01;  ///< s, largest step (the sign comes from the duration)
  /// Steps are also limited so that no state coordinate, scaled as in the
  /// metric (StateManifold::scale()), moves more than this per step at the
  /// rate g(x, u) of the step's start: fast motions get short steps, slow
  /// ones the full `step`. 0 disables the limit.
  double max_rotation = 0.2;
  /// Local error control of rk4 and projected-rk4: the field at a step's end
  /// (the next step's first stage, so almost free) gives a third-order
  /// solution embedded in the same stages, y3 = y4 + h (g(x1) - k4) / 6; a
  /// step whose |y3 - y4|, scaled as in the metric (max over coordinates),
  /// exceeds this is halved and taken again. It catches what max_rotation
  /// cannot see: an acceleration that turns sharply within one step. The
  /// estimate can be several times low (it is of the step's own order on
  /// mechanical systems), so a step whose estimate is above
  /// kConfirmedEstimate times this is also measured by step doubling and
  /// must pass that too. 0 disables the control.
  double local_error = 3e-4;
  double implicit_tolerance = 1e-10;  ///< trapezoid: on the chart-coordinate update
  int implicit_iterations = 12;
};

/// Why a step was refused. Every refusal leaves the state at the last good one.
enum class StepStatus {
  ok,
  newton_failed,       ///< psi did not converge
  implicit_failed,     ///< the trapezoidal equations did not converge
  singularity_margin,  ///< |b| would exceed 1 / margin
  velocity_limit,
  position_limit,
  not_finite,
  dynamics_failed,  ///< constrained dynamics singular
  atlas_full,       ///< a new chart was needed and the atlas has max_charts
  chart_failed,     ///< no chart could be made at the new state (F_x lost rank)
  collision,        ///< a checked pair would come closer than the clearance
  inaccurate        // the error estimate stayed above local_error down to kMinErrorStep
};
const char* to_string(StepStatus status);

/// Whether x respects the velocity and position limits and the singularity
/// margin: ok, or the first violated one (the one feasibility test of every
/// integrator, the gap closing and the OMPL adapter).
StepStatus state_limits(const StateManifold& manifold, Eigen::Ref<const VecX> x);
/// Whether one step of h from x0 to x1, with the rates dx0 and dx1 (g(x, u)
/// at its ends), keeps those limits between its ends too: every position,
/// velocity and b followed by its cubic Hermite interpolant. A plan's samples
/// are a step apart, and `check` holds the motion between them to the limits.
StepStatus state_limits_between(const StateManifold& manifold, const VecX& x0, const VecX& x1, const VecX& dx0,
                                const VecX& dx1, double h);

/// A state on X and the chart it is expressed in.
struct ManifoldState {
  VecX x;
  int chart = -1;
};

/// With a CollisionChecker every state keeps the clearance, and so does the
/// motion between two states (docs/COLLISIONS.md): a step is at most
/// kSweepShare (d - clearance) / s long, d the distance and s the approach
/// speed at its start, and is refused unless sweep_keeps_clearance holds over
/// it. A motion whose allowed step falls below kMinSweepStep stops there
/// (StepStatus::collision): it is sliding into the clearance.
inline constexpr double kSweepShare = 0.5;
inline constexpr double kMinSweepStep = 1e-5;  ///< s
/// Error control halves a step at most down to this.
inline constexpr double kMinErrorStep = 1e-6;  ///< s
/// Steps whose embedded error estimate is above this share of local_error
/// are confirmed by step doubling (3-6% of the throw's steps).
inline constexpr double kConfirmedEstimate = 0.25;

class LocalIntegrator {
 public:
  /// `collisions` (optional, not owned) must outlive the integrator; it is
  /// used from the integrator's thread only.
  LocalIntegrator(Atlas& atlas, IntegratorSettings settings, CollisionChecker* collisions = nullptr);

  /// One step of h seconds (h < 0: backward). On success `state` advances.
  StepStatus step(ManifoldState& state, const VecX& u, double h);

  /// Integrates for `duration` seconds (negative: backward) in steps of at
  /// most settings.step (shorter where the state moves fast, see
  /// max_rotation), calling `on_step(t, state)` after every accepted step.
  /// The step sequence depends only on the states, so integrating for the
  /// time of any step reached reproduces the same states. Stops at the first
  /// refused step; returns its status and leaves in `elapsed` the time
  /// actually integrated (signed).
  StepStatus integrate(ManifoldState& state, const VecX& u, double duration, double& elapsed,
                       const std::function<void(double, const ManifoldState&)>& on_step = {});
  /// The same steps, stopped (with StepStatus::ok) after the first one at
  /// which `go_on(t, state)` returns false: a caller that has what it needs
  /// from a motion does not integrate the rest.
  StepStatus integrate_while(ManifoldState& state, const VecX& u, double duration, double& elapsed,
                             const std::function<bool(double, const ManifoldState&)>& go_on);

  const IntegratorSettings& settings() const { return settings_; }
  Atlas& atlas() { return *atlas_; }
  const ChartWorkspace& workspace() const { return work_; }  // its psi counters, for profiles

 private:
  /// G(y) = T^T g(psi(y), u) in chart `c`, psi's Newton starting near
  /// `near` (psi(y) lands in x_stage_); false when psi or the dynamics fail.
  bool chart_field(const Chart& c, const VecX& y, const VecX& u, VecX& g_y, const VecX& near);
  /// Classical RK4's stages in the ambient space from x, g(x, u) given in
  /// work_.manifold.dx: k_ holds them (the error control reads the fourth), `end`
  /// receives x + h/6 (k1 + 2 k2 + 2 k3 + k4) (it is written last, so it may
  /// be x itself).
  void ambient_rk4(const VecX& x, const VecX& u, double h, VecX& end);
  StepStatus step_rk4(const Chart& c, const VecX& u, double h);
  StepStatus step_trapezoid(const Chart& c, const VecX& u, double h);
  StepStatus step_ambient(ManifoldState& state, const VecX& u, double h);
  /// RK4 in the ambient space into x_next_, then moved back onto X.
  StepStatus step_projected(const VecX& x, const VecX& u, double h);
  StepStatus check_limits(const VecX& x) const;
  /// Distance and approach speed at x (remembered for the last x asked about:
  /// a step's end is the next one's start).
  void probe(const VecX& x, double& distance, double& speed);
  /// The longest step from x the clearance allows (infinity without checks).
  double sweep_step(const VecX& x);
  /// Whether the step of h from x0 to x1 keeps the clearance.
  bool sweep_clear(const VecX& x0, const VecX& x1, double h);
  StepStatus chart_failure() const;
  /// The step to take from x; leaves g(x, u) in work_.manifold.dx.
  double step_length(const VecX& x, const VecX& u);
  /// One step, given g(state.x, u) in work_.manifold.dx.
  StepStatus advance(ManifoldState& state, const VecX& u, double h);
  /// Whether the step of h to x_next_ (fourth stage's ambient field in
  /// k_[3]) keeps its error estimate within settings_.local_error; leaves
  /// g(x_next_, u) in end_field_ for the next step.
  bool accurate(const VecX& u, double h);
  /// g(x_next_, u) into end_field_: the next step's first stage when that
  /// step is accepted.
  void field_at_end(const VecX& u);
  /// state_limits_between for the step of h from x_start_ (rates in
  /// dx_start_) to x_next_; leaves g(x_next_, u) in end_field_.
  StepStatus limits_between(const VecX& u, double h);
  /// The error of the step of h from x_start_ (ambient end in x_ambient_,
  /// stages in k_) by step doubling, scaled as in the metric.
  double doubling_error(const VecX& u, double h);

  Atlas* atlas_;
  const StateManifold* manifold_;
  const Model* model_;
  IntegratorSettings settings_;
  CollisionChecker* collisions_;
  VecX probe_x_, probe_q_, probe_v_;
  double probe_distance_ = 0.0, probe_speed_ = 0.0;
  ChartWorkspace work_;
  /// g(end_x_, end_u_), computed by the error control at the last step's
  /// end: the next step's first stage when that step is accepted.
  ManifoldData end_field_;
  VecX end_x_, end_u_;
  bool end_valid_ = false;
  /// Scratch (sized once).
  VecX dx_start_;  ///< g(x_start_, u): the stages overwrite work_.manifold.dx
  VecX y0_, y1_, y_stage_, x_start_, x_stage_, x_next_, x_ambient_, x_half_, q_next_, v_next_, g0_, g1_, k_[4],
      residual_, update_;
  MatX jacobian_;
  Eigen::PartialPivLU<MatX> jacobian_lu_;
};

}  // namespace kinoatlas
