#include <kinoatlas/model/task_space_state.hpp>

#include <kinoatlas/model/closure.hpp>
#include <kinoatlas/model/kinematics.hpp>
#include <kinoatlas/model/spatial_kinematics.hpp>

#include <Eigen/QR>
#include <fmt/format.h>

namespace kinoatlas {

namespace {

// Relative rank tolerance of the Newton system.
constexpr double kRankTolerance = 1e-9;

// F(q) and F_q: every closure row, then the end effector's position error.
class TaskSpaceSystem {
 public:
  TaskSpaceSystem(const Model& model, const VecX& position)
      : model_(model), target_(position), closure_(model), planar_walk_(model), spatial_walk_(model) {}

  int dims() const { return model_.spatial ? 3 : 2; }

  void evaluate(const VecX& q, VecX& f, MatX& f_q) {
    if (model_.spatial) {
      compute_all_spatial_closure_rows(model_, q, phi_, phi_q_, closure_);
    } else {
      compute_closure(model_, q, nullptr, ClosureOrder::jacobian, closure_);
      phi_ = closure_.phi;
      phi_q_ = closure_.phi_q;
    }
    const int ne = static_cast<int>(phi_.size()), d = dims();
    f.resize(ne + d);
    f_q.resize(ne + d, model_.nq());
    f.head(ne) = phi_;
    f_q.topRows(ne) = phi_q_;
    const EndEffector& ee = *model_.end_effector;
    if (model_.spatial) {
      walk_spatial_path(model_, model_.link_paths[ee.link], ee.point, q, nullptr, spatial_walk_);
      f.tail(d) = spatial_walk_.point - target_;
      f_q.bottomRows(d) = spatial_walk_.jacobian.topRows<3>();
    } else {
      walk_path(model_, model_.link_paths[ee.link], ee.point, q, nullptr, planar_walk_);
      f.tail(d) = planar_walk_.point - target_;
      f_q.bottomRows(d) = planar_walk_.jacobian.topRows<2>();
    }
  }

 private:
  const Model& model_;
  VecX target_;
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

TaskSpaceState solve_task_space_state(const Model& model, const VecX& position, const VecX& velocity, const VecX& guess,
                                      const TaskSpaceSettings& settings) {
  TaskSpaceState out;
  out.q = guess;
  out.v = VecX::Zero(model.nq());
  if (!model.end_effector) {
    out.status = TaskSpaceStatus::no_end_effector;
    out.message = fmt::format("model '{}' has no end_effector to place", model.name);
    return out;
  }
  TaskSpaceSystem system(model, position);
  VecX f;
  MatX f_q;
  Eigen::CompleteOrthogonalDecomposition<MatX> solver;
  solver.setThreshold(kRankTolerance);
  for (;;) {
    system.evaluate(out.q, f, f_q);
    out.residual = f.norm();
    if (!std::isfinite(out.residual)) break;
    if (out.residual <= settings.tolerance || out.iterations == settings.max_iterations) break;
    solver.compute(f_q);
    out.q -= solver.solve(f);  // the least-squares, minimum-norm Newton step
    ++out.iterations;
  }
  if (!(out.residual <= settings.tolerance)) {
    out.status = TaskSpaceStatus::out_of_reach;
    out.message = fmt::format(
        "out of reach: the loops and the end effector's position leave a residual of {:.3g} "
        "after {} Newton steps",
        out.residual, out.iterations);
    return out;
  }
  for (int i = 0; i < model.nq(); ++i) out.q[i] = wrapped(model.joints[i], out.q[i]);
  solver.compute(f_q);
  out.free_coordinates = model.nq() - static_cast<int>(solver.rank());
  if (out.free_coordinates > 0) {
    out.status = TaskSpaceStatus::underdetermined;
    out.message = fmt::format(
        "the end effector's position leaves {} of model '{}''s {} coordinates free: give this "
        "state in joint space (q, v)",
        out.free_coordinates, model.name, model.nq());
    return out;
  }
  VecX rates = VecX::Zero(f.size());
  rates.tail(velocity.size()) = velocity;
  out.v = solver.solve(rates);
  out.joint = outside_limits(model, out.q);
  if (out.joint >= 0) {
    const Joint& joint = model.joints[out.joint];
    out.status = TaskSpaceStatus::outside_limits;
    out.message = fmt::format("outside the joint limits: {} = {:.6g} is not within [{:.6g}, {:.6g}] (residual {:.3g})",
                              joint.name, out.q[out.joint], joint.lower.value_or(-INFINITY),
                              joint.upper.value_or(INFINITY), out.residual);
  }
  return out;
}

}  // namespace kinoatlas
