#include <kinoatlas/model/task_space_state.hpp>

#include <kinoatlas/model/closure.hpp>
#include <kinoatlas/model/kinematics.hpp>
#include <kinoatlas/model/spatial_kinematics.hpp>

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <fmt/format.h>

namespace kinoatlas {

namespace {

// Relative rank tolerance of the Newton system.
constexpr double kRankTolerance = 1e-9;
// Relative error of the rates' least-squares solution beyond which the
// velocity asked for is not one the joints can give (a Delta turning).
constexpr double kRateTolerance = 1e-9;

// Rows of the end effector's pose in F: its position, and its orientation
// when one is given (3 rows in space, 1 in the plane).
int pose_rows(const Model& model, const EndEffectorTarget& target) {
  const int position = model.spatial ? 3 : 2;
  return target.orientation ? position + (model.spatial ? 3 : 1) : position;
}

// F(q) and F_q: every closure row, then the end effector's position error
// and orientation error. In space the orientation error is the rotation
// vector of R(q) R_target^T in the world frame; its derivative is the
// angular Jacobian up to a factor that tends to the identity as the error
// vanishes, so Newton keeps its quadratic convergence.
class TaskSpaceSystem {
 public:
  TaskSpaceSystem(const Model& model, const EndEffectorTarget& target)
      : model_(model), target_(target), closure_(model), planar_walk_(model), spatial_walk_(model) {}

  void evaluate(const VecX& q, VecX& f, MatX& f_q) {
    if (model_.spatial) {
      compute_all_spatial_closure_rows(model_, q, phi_, phi_q_, closure_);
    } else {
      compute_closure(model_, q, nullptr, ClosureOrder::jacobian, closure_);
      phi_ = closure_.phi;
      phi_q_ = closure_.phi_q;
    }
    const int ne = static_cast<int>(phi_.size()), d = pose_rows(model_, target_);
    f.resize(ne + d);
    f_q.resize(ne + d, model_.nq());
    f.head(ne) = phi_;
    f_q.topRows(ne) = phi_q_;
    const EndEffector& ee = *model_.end_effector;
    if (model_.spatial) {
      walk_spatial_path(model_, model_.link_paths[ee.link], ee.point, q, nullptr, spatial_walk_);
      f.segment<3>(ne) = spatial_walk_.point - target_.position;
      f_q.middleRows<3>(ne) = spatial_walk_.jacobian.topRows<3>();
      if (target_.orientation) {
        const Eigen::AngleAxisd error(spatial_walk_.rotation * target_.orientation->transpose());
        f.tail<3>() = error.angle() * error.axis();
        f_q.bottomRows<3>() = spatial_walk_.jacobian.bottomRows<3>();
      }
    } else {
      walk_path(model_, model_.link_paths[ee.link], ee.point, q, nullptr, planar_walk_);
      f.segment<2>(ne) = planar_walk_.point - target_.position;
      f_q.middleRows<2>(ne) = planar_walk_.jacobian.topRows<2>();
      if (target_.orientation) {
        const double angle = std::atan2((*target_.orientation)(1, 0), (*target_.orientation)(0, 0));
        f[ne + 2] = std::remainder(planar_walk_.angle - angle, 2.0 * M_PI);
        f_q.bottomRows<1>() = planar_walk_.jacobian.bottomRows<1>();
      }
    }
  }

 private:
  const Model& model_;
  const EndEffectorTarget& target_;
  ClosureData closure_;
  VecX phi_;  // every closure row (all six per loop in space)
  MatX phi_q_;
  PathKinematics planar_walk_;
  SpatialPathKinematics spatial_walk_;
};

// The first coordinate beyond its position limits, or -1.
int outside_limits(const Model& model, const VecX& q) {
  for (int i = 0; i < model.nq(); ++i) {
    const Joint& joint = model.joints[i];
    if ((joint.lower && q[i] < *joint.lower) || (joint.upper && q[i] > *joint.upper)) return i;
  }
  return -1;
}

}  // namespace

Mat3 roll_pitch_yaw_rotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll, Vec3::UnitX()))
      .toRotationMatrix();
}

namespace {

using Solver = Eigen::CompleteOrthogonalDecomposition<MatX>;

// Least-squares, minimum-norm Newton steps from out.q until ||F|| is at the
// tolerance; false if it is not reached.
bool newton(TaskSpaceSystem& system, const TaskSpaceSettings& settings, Solver& solver, TaskSpaceState& out, VecX& f,
            MatX& f_q) {
  for (;;) {
    system.evaluate(out.q, f, f_q);
    out.residual = f.norm();
    if (!std::isfinite(out.residual)) return false;
    if (out.residual <= settings.tolerance) return true;
    if (out.iterations == settings.max_iterations) return false;
    solver.compute(f_q);
    out.q -= solver.solve(f);
    ++out.iterations;
  }
}

TaskSpaceState refused(TaskSpaceState out, TaskSpaceStatus status, std::string message) {
  out.status = status;
  out.message = std::move(message);
  return out;
}

// (0, velocity, angular velocity), as F's rows.
VecX pose_rates(const Model& model, const EndEffectorTarget& target, int rows) {
  VecX rates = VecX::Zero(rows);
  const int d = pose_rows(model, target), position = model.spatial ? 3 : 2;
  if (target.velocity.size() > 0) rates.segment(rows - d, position) = target.velocity;
  if (target.orientation && target.angular_velocity.size() > 0) rates.tail(d - position) = target.angular_velocity;
  return rates;
}

}  // namespace

TaskSpaceState solve_task_space_state(const Model& model, const EndEffectorTarget& target, const VecX& guess,
                                      const TaskSpaceSettings& settings) {
  TaskSpaceState out;
  out.q = guess;
  out.v = VecX::Zero(model.nq());
  if (!model.end_effector)
    return refused(out, TaskSpaceStatus::no_end_effector,
                   fmt::format("model '{}' has no end_effector to place", model.name));
  const char* what = target.orientation ? "pose" : "position";
  TaskSpaceSystem system(model, target);
  VecX f;
  MatX f_q;
  Solver solver;
  solver.setThreshold(kRankTolerance);
  if (!newton(system, settings, solver, out, f, f_q))
    return refused(out, TaskSpaceStatus::out_of_reach,
                   fmt::format("out of reach: the loops and the end effector's {} leave a residual of {:.3g} "
                               "after {} Newton steps",
                               what, out.residual, out.iterations));
  for (int i = 0; i < model.nq(); ++i) out.q[i] = wrapped(model.joints[i], out.q[i]);
  solver.compute(f_q);
  out.free_coordinates = model.nq() - static_cast<int>(solver.rank());
  if (out.free_coordinates > 0)
    return refused(out, TaskSpaceStatus::underdetermined,
                   fmt::format("the end effector's {} leaves {} of model '{}''s {} coordinates free{}: give {}"
                               "this state in joint space (q, v)",
                               what, out.free_coordinates, model.name, model.nq(),
                               target.orientation ? " (the joints lose freedoms in this configuration)" : "",
                               target.orientation ? "" : "its orientation, or "));
  const VecX rates = pose_rates(model, target, static_cast<int>(f.size()));
  out.v = solver.solve(rates);
  const double rate_error = (f_q * out.v - rates).norm();
  if (!(rate_error <= kRateTolerance * std::max(1.0, rates.norm())))
    return refused(out, TaskSpaceStatus::velocity_unreachable,
                   fmt::format("the joints cannot move the end effector at this velocity here (least-squares "
                               "error {:.3g})",
                               rate_error));
  out.joint = outside_limits(model, out.q);
  if (out.joint >= 0) {
    const Joint& joint = model.joints[out.joint];
    return refused(out, TaskSpaceStatus::outside_limits,
                   fmt::format("outside the joint limits: {} = {:.6g} is not within [{:.6g}, {:.6g}] (residual {:.3g})",
                               joint.name, out.q[out.joint], joint.lower.value_or(-INFINITY),
                               joint.upper.value_or(INFINITY), out.residual));
  }
  return out;
}

TaskSpaceState solve_task_space_state(const Model& model, const VecX& position, const VecX& velocity, const VecX& guess,
                                      const TaskSpaceSettings& settings) {
  return solve_task_space_state(model, EndEffectorTarget{position, velocity, std::nullopt, VecX()}, guess, settings);
}

}  // namespace kinoatlas
