#include <kinoatlas/model/kinematics.hpp>

#include "model/path_length.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <limits>

namespace kinoatlas {

namespace {

// Rotation of the link entered relative to the link left, per unit of q
// (a planar revolute axis is +z or -z).
double turn_rate(const Joint& joint, int direction) {
  return joint.type == JointType::revolute ? direction * joint.axis.z() : 0.0;
}

// A planar model's points and directions lie in z = 0.
Vec2 in_plane(const Vec3& p) { return p.head<2>(); }

// d/dt of the (x, y) Jacobian column of step i of a walk (its rates
// filled): w_j perp(dx/dt - do_j/dt) for a revolute joint, a slide's axis
// turning with the link it leaves.
Vec2 jacobian_rate_column(const Model& model, const PathStep& step, std::size_t i, const PathKinematics& walk) {
  const Joint& joint = model.joints[step.joint];
  if (joint.type == JointType::revolute)
    return turn_rate(joint, step.direction) * perp(walk.point_rate - walk.joint_point_rate[i]);
  return step.direction * walk.leaving_angular_rate[i] * perp(walk.slide_axis[i]);
}

}  // namespace

PathKinematics::PathKinematics(const Model& model) : jacobian(Mat3X::Zero(3, model.nq())) {
  const int n = detail::longest_path(model);
  joint_point.resize(n);
  joint_point_rate.resize(n);
  slide_axis.resize(n);
  leaving_angular_rate.resize(n);
  step_angle.assign(n, std::numeric_limits<double>::quiet_NaN());  // NaN matches no angle
  step_rotation.assign(n, Mat2::Identity());
}

void walk_path(const Model& model, const Path& path, const Vec3& local_point, const VecX& q, const VecX* v,
               PathKinematics& out) {
  Vec2 origin(0.0, 0.0), origin_rate(0.0, 0.0);
  double angle = 0.0, omega = 0.0;
  Mat2 rotation = Mat2::Identity();  // of the link being left, then entered
  for (std::size_t i = 0; i < path.size(); ++i) {
    const Joint& joint = model.joints[path[i].joint];
    const int dir = path[i].direction;
    const int j = path[i].joint;
    const Vec2 from_point = in_plane(dir > 0 ? joint.parent_point : joint.child_point);
    const Vec2 to_point = in_plane(dir > 0 ? joint.child_point : joint.parent_point);

    const Vec2 arm = rotation * from_point;
    Vec2 attach = origin + arm;
    Vec2 attach_rate = origin_rate + omega * perp(arm);
    out.joint_point[i] = attach;
    out.joint_point_rate[i] = attach_rate;
    out.leaving_angular_rate[i] = omega;

    if (joint.type == JointType::revolute) {
      angle += turn_rate(joint, dir) * q[j];
      if (v) omega += turn_rate(joint, dir) * (*v)[j];
      if (!(out.step_angle[i] == angle)) {
        out.step_angle[i] = angle;
        out.step_rotation[i] = Eigen::Rotation2Dd(angle).toRotationMatrix();
      }
      rotation = out.step_rotation[i];
    } else {
      const Vec2 axis = rotation * in_plane(joint.axis);
      out.slide_axis[i] = axis;
      attach += dir * q[j] * axis;
      if (v) attach_rate += dir * ((*v)[j] * axis + q[j] * omega * perp(axis));
    }
    const Vec2 back = rotation * to_point;
    origin = attach - back;
    origin_rate = attach_rate - omega * perp(back);
  }
  const Vec2 arm = rotation * in_plane(local_point);
  out.point = origin + arm;
  out.angle = angle;
  out.point_rate = origin_rate + omega * perp(arm);
  out.angular_rate = omega;

  out.jacobian.setZero();
  out.jacobian_rate_times_v.setZero();
  for (std::size_t i = 0; i < path.size(); ++i) {
    const Joint& joint = model.joints[path[i].joint];
    const int dir = path[i].direction;
    const int j = path[i].joint;
    if (joint.type == JointType::revolute) {
      const double w = turn_rate(joint, dir);
      out.jacobian.col(j) << w * perp(out.point - out.joint_point[i]), w;
    } else {
      out.jacobian.col(j) << dir * out.slide_axis[i], 0.0;
    }
    if (v) out.jacobian_rate_times_v.head<2>() += (*v)[j] * jacobian_rate_column(model, path[i], i, out);
  }
}

void path_jacobian_rate(const Model& model, const Path& path, const PathKinematics& walk,
                        Eigen::Ref<Eigen::Matrix<double, 2, Eigen::Dynamic>> rate) {
  rate.setZero();
  for (std::size_t i = 0; i < path.size(); ++i) rate.col(path[i].joint) = jacobian_rate_column(model, path[i], i, walk);
}

void path_hessian(const Model& model, const Path& path, const PathKinematics& walk,
                  Eigen::Ref<Eigen::Matrix<double, 2, Eigen::Dynamic>> hessian) {
  const int nq = model.nq();
  hessian.setZero();
  // d(column j)/dq_k. Column j of a revolute joint is w_j perp(x - o_j); the
  // point x moves with every joint of the path, the joint point o_j only with
  // the joints before it. A slide axis turns with the revolute joints before it.
  for (std::size_t a = 0; a < path.size(); ++a) {
    const Joint& ja = model.joints[path[a].joint];
    const int j = path[a].joint;
    for (std::size_t b = 0; b < path.size(); ++b) {
      const Joint& jb = model.joints[path[b].joint];
      const int k = path[b].joint;
      Vec2 d;
      if (ja.type == JointType::revolute) {
        // column k evaluated at x, minus at o_j when k comes before j
        Vec2 dx = walk.jacobian.col(k).head<2>();
        if (b < a) {
          const Vec2 dxo =
              jb.type == JointType::revolute
                  ? Vec2(turn_rate(jb, path[b].direction) * perp(walk.joint_point[a] - walk.joint_point[b]))
                  : Vec2(path[b].direction * walk.slide_axis[b]);
          dx -= dxo;
        }
        d = turn_rate(ja, path[a].direction) * perp(dx);
      } else {
        const double turn = (b < a) ? turn_rate(jb, path[b].direction) : 0.0;
        d = path[a].direction * turn * perp(walk.slide_axis[a]);
      }
      hessian.col(j * nq + k) = d;
    }
  }
}

Vec2 link_point_position(const Model& model, int link, const Vec3& local_point, const VecX& q,
                         PathKinematics& scratch) {
  walk_path(model, model.link_paths[link], local_point, q, nullptr, scratch);
  return scratch.point;
}

}  // namespace kinoatlas
