#include <kinoatlas/core/error.hpp>
#include <kinoatlas/execution/computed_torque.hpp>
#include <kinoatlas/execution/state_estimator.hpp>
#include <kinoatlas/execution/tracking.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>
#include <kinoatlas/model/kinematics.hpp>
#include <kinoatlas/model/spatial_kinematics.hpp>

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <random>
#include <tuple>

namespace kinoatlas {

namespace {

// The plan's start, off by `error` in every actuated joint (the rest by
// forward kinematics, in the same assembly mode).
void perturbed_start(const Model& model, const Sample& first, double error, VecX& q, VecX& v) {
  ActuatorStateEstimator start(model);
  start.reset(first.q);
  VecX qa(model.na()), va(model.na());
  for (int a = 0; a < model.na(); ++a) {
    qa[a] = first.q[model.actuated[a]] + error;
    va[a] = first.v[model.actuated[a]];
  }
  if (start.estimate(qa, va) != EstimateStatus::ok)
    throw InputError("", 0, "initial_error", "the perturbed start cannot be assembled");
  q = start.q();
  v = start.v();
}

// Where the model's end effector is, planar (z = 0) or spatial: the
// tracking error in task space.
class EndEffectorPoint {
 public:
  explicit EndEffectorPoint(const Model& model) : model_(model), planar_(model), spatial_(model) {}
  Vec3 at(const VecX& q) {
    const EndEffector& ee = *model_.end_effector;
    if (model_.spatial) {
      walk_spatial_path(model_, model_.link_paths[ee.link], ee.point, q, nullptr, spatial_);
      return spatial_.point;
    }
    walk_path(model_, model_.link_paths[ee.link], ee.point, q, nullptr, planar_);
    return Vec3(planar_.point.x(), planar_.point.y(), 0.0);
  }

 private:
  const Model& model_;
  PathKinematics planar_;
  SpatialPathKinematics spatial_;
};

// One execution of a plan: the robot, the controller, the reference and
// the report, stepped one control period at a time.
class TrackingRun {
 public:
  TrackingRun(const Model& model, SimulatedRobot& robot, const TrackingSettings& settings, TrackingResult& result)
      : model_(model),
        robot_(robot),
        settings_(settings),
        result_(result),
        report_(result.report),
        controller_(model, settings.kp, settings.kd),
        reference_(model),
        estimator_(model),
        dynamics_(model),
        end_effector_(model),
        rng_(settings.seed),
        limit_(effort_limits(model)),
        qa_(model.na()),
        va_(model.na()) {}

  void start(const Sample& first) {
    t_ = first.t;
    perturbed_start(model_, first, settings_.initial_error, q_, v_);
    robot_.reset(q_, v_);
    robot_.state(q_, v_);
    estimator_.reset(q_);
    report_.min_abs_det = std::abs(singularity_function(model_, q_, dynamics_));  // even with no step
  }
  // Sample interval [s, next) in steps of at most settings.step; false once
  // the run has failed.
  bool interval(const Sample& s, double dt);
  void finish() {
    record(VecX::Zero(model_.na()));
    report_.rms_error = report_.steps > 0 ? std::sqrt(sum_sq_ / report_.steps) : 0.0;
  }

 private:
  bool command(const Sample& s);
  void measure();
  void record(const VecX& u) { result_.executed.samples.push_back({t_, q_, v_, u, std::nullopt}); }
  bool fail(bool& flag, const std::string& what) {
    flag = true;
    report_.message = fmt::format("t = {:.3f} s: {}", t_, what);
    return false;
  }

  const Model& model_;
  SimulatedRobot& robot_;
  const TrackingSettings& settings_;
  TrackingResult& result_;
  TrackingReport& report_;
  ComputedTorque controller_;
  ProjectedRk4 reference_;
  ActuatorStateEstimator estimator_;
  DynamicsData dynamics_;
  EndEffectorPoint end_effector_;
  Rng rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  VecX limit_, qa_, va_, u_, q_, v_, q_ref_, v_ref_;  // (q_, v_): the robot's state, read after every step
  double t_ = 0.0, sum_sq_ = 0.0;
};

// The action of one control step into u_: the controller's from the
// estimated state, or the plan's (replay).
bool TrackingRun::command(const Sample& s) {
  if (!settings_.feedback) {
    u_ = s.u;
    for (int a = 0; a < model_.na(); ++a)
      report_.max_effort_ratio = std::max(report_.max_effort_ratio, std::abs(u_[a]) / limit_[a]);
    return true;
  }
  for (int a = 0; a < model_.na(); ++a) {
    qa_[a] = q_[model_.actuated[a]] + settings_.sensor_noise * noise_(rng_);
    va_[a] = v_[model_.actuated[a]] + settings_.sensor_noise * noise_(rng_);
  }
  const EstimateStatus status = estimator_.estimate(qa_, va_);
  if (status != EstimateStatus::ok)
    return fail(report_.estimator_failed, fmt::format("the state estimate failed: {}", to_string(status)));
  try {
    u_ = controller_.control(estimator_.q(), estimator_.v(), q_ref_, v_ref_, s.u);
  } catch (const NumericalError& e) {
    return fail(report_.estimator_failed, fmt::format("inverse dynamics failed: {}", e.what()));
  }
  report_.max_effort_ratio = std::max(report_.max_effort_ratio, controller_.effort_ratio());
  if (controller_.saturated()) ++report_.saturated_steps;
  return true;
}

// Errors after a step, against the reference at the same time.
void TrackingRun::measure() {
  double error = 0.0, full = 0.0;
  for (int j = 0; j < model_.nq(); ++j) {
    const double e = std::abs(wrapped(model_.joints[j], q_[j] - q_ref_[j]));
    full = std::max(full, e);
    if (model_.joints[j].actuated) error = std::max(error, e);
    report_.max_velocity_error = std::max(report_.max_velocity_error, std::abs(v_[j] - v_ref_[j]));
  }
  report_.max_error = std::max(report_.max_error, error);
  report_.max_full_error = std::max(report_.max_full_error, full);
  if (model_.end_effector)
    report_.max_end_effector_error =
        std::max(report_.max_end_effector_error, (end_effector_.at(q_) - end_effector_.at(q_ref_)).norm());
  report_.final_error = error;
  sum_sq_ += error * error;
  report_.max_loop_residual = std::max(report_.max_loop_residual, robot_.loop_residual());
  report_.min_abs_det = std::min(report_.min_abs_det, std::abs(singularity_function(model_, q_, dynamics_)));
}

bool TrackingRun::interval(const Sample& s, double dt) {
  const int n = std::max(1, static_cast<int>(std::ceil(dt / settings_.step - 1e-9)));
  const double h = dt / n;
  q_ref_ = s.q;
  v_ref_ = s.v;
  for (int k = 0; k < n; ++k) {
    if (!command(s)) return false;
    record(u_);
    try {
      robot_.step(u_, h);
      reference_.step(model_, q_ref_, v_ref_, s.u, h);
    } catch (const NumericalError& e) {
      result_.executed.samples.pop_back();
      return fail(report_.engine_failed, fmt::format("the simulation failed: {}", e.what()));
    }
    t_ += h;
    ++report_.steps;
    robot_.state(q_, v_);
    measure();
    if (const std::string pair = robot_.contact(); !pair.empty())
      return fail(report_.contact, fmt::format("contact at t = {:.3f} s: {} touch", t_, pair));
  }
  return true;
}

}  // namespace

namespace {

void require_in_range(const TrackingSettings& s, const Trajectory& plan) {
  for (const auto& [value, lo, hi, field] : {std::tuple{s.kp, 0.0, 1e6, "kp"},
                                             {s.kd, 0.0, 1e4, "kd"},
                                             {s.step, 1e-5, 0.01, "step"},
                                             {s.initial_error, -1.0, 1.0, "initial_error"},
                                             {s.sensor_noise, 0.0, 1.0, "sensor_noise"}})
    if (!(value >= lo && value <= hi)) throw InputError("", 0, field, fmt::format("must be in [{:g}, {:g}]", lo, hi));
  const double steps = plan.duration() / s.step;
  if (steps > kMaxTrackingSteps)
    throw InputError(source_name(plan), 0, "samples",
                     fmt::format("the plan lasts {:.4g} s: {:.3g} steps of {:g} s, more than the {:.0e} an execution "
                                 "may take",
                                 plan.duration(), steps, s.step, kMaxTrackingSteps));
}

}  // namespace

TrackingResult track(const Model& model, const Trajectory& plan, SimulatedRobot& robot,
                     const TrackingSettings& settings) {
  if (plan.samples.size() < 2) throw InputError(source_name(plan), 0, "samples", "needs at least two samples");
  if (plan.coordinates != model.coordinate_names())
    throw InputError(source_name(plan), 0, "coordinates", "do not match the model's joints");
  require_in_range(settings, plan);
  TrackingResult result;
  result.executed = make_trajectory(model);
  result.engine = robot.name();
  TrackingRun run(model, robot, settings, result);
  run.start(plan.samples.front());
  for (std::size_t i = 0; i + 1 < plan.samples.size(); ++i) {
    const double dt = plan.samples[i + 1].t - plan.samples[i].t;
    if (dt <= 1e-12) continue;  // the junction's zero-length interval
    if (!run.interval(plan.samples[i], dt)) break;
  }
  run.finish();
  return result;
}

}  // namespace kinoatlas
