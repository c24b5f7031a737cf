#include <kinoatlas/model/spatial_kinematics.hpp>

#include "model/path_length.hpp"

#include <Eigen/Geometry>

#include <algorithm>

namespace kinoatlas {

SpatialPathKinematics::SpatialPathKinematics(const Model& model) : jacobian(Mat6X::Zero(6, model.nq())) {
  const std::size_t n = static_cast<std::size_t>(detail::longest_path(model));
  joint_point.resize(n);
  joint_point_rate.resize(n);
  joint_axis.resize(n);
  leaving_angular_rate.resize(n);
}

namespace {

// d/dt of column j of the walk's Jacobian: (a_j x (x - o_j), a_j) of a
// revolute joint, (a_j, 0) of a prismatic one. The axis turns with the link
// it is fixed in, the one the walk leaves.
Vec6 jacobian_rate_column(const Model& model, const PathStep& step, std::size_t i, const SpatialPathKinematics& walk) {
  const Vec3& axis = walk.joint_axis[i];
  const Vec3 axis_rate = walk.leaving_angular_rate[i].cross(axis);
  Vec6 column;
  if (model.joints[step.joint].type == JointType::revolute) {
    const Vec3 lever = walk.point - walk.joint_point[i], lever_rate = walk.point_rate - walk.joint_point_rate[i];
    column << axis_rate.cross(lever) + axis.cross(lever_rate), axis_rate;
  } else {
    column << axis_rate, Vec3::Zero();
  }
  return column;
}

}  // namespace

void walk_spatial_path(const Model& model, const Path& path, const Vec3& local_point, const VecX& q, const VecX* v,
                       SpatialPathKinematics& out) {
  Vec3 origin = Vec3::Zero(), origin_rate = Vec3::Zero(), omega = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();  // of the link being left, then entered
  for (std::size_t i = 0; i < path.size(); ++i) {
    const Joint& joint = model.joints[path[i].joint];
    const int dir = path[i].direction;
    const double qj = q[path[i].joint];
    const double vj = v ? (*v)[path[i].joint] : 0.0;
    const Vec3& from_point = dir > 0 ? joint.parent_point : joint.child_point;
    const Vec3& to_point = dir > 0 ? joint.child_point : joint.parent_point;

    const Vec3 arm = rotation * from_point;
    Vec3 attach = origin + arm;
    Vec3 attach_rate = origin_rate + omega.cross(arm);
    // The axis has the same coordinates in parent and child frames (the
    // joint turns or slides about it), so either side gives its direction.
    const Vec3 axis = dir * (rotation * joint.axis);
    out.joint_point[i] = attach;
    out.joint_point_rate[i] = attach_rate;
    out.joint_axis[i] = axis;
    out.leaving_angular_rate[i] = omega;

    if (joint.type == JointType::revolute) {
      rotation = Eigen::AngleAxisd(qj, axis).toRotationMatrix() * rotation;
      omega += vj * axis;
    } else {
      attach += qj * axis;
      attach_rate += vj * axis + qj * omega.cross(axis);
    }
    const Vec3 back = rotation * to_point;
    origin = attach - back;
    origin_rate = attach_rate - omega.cross(back);
  }
  const Vec3 arm = rotation * local_point;
  out.point = origin + arm;
  out.rotation = rotation;
  out.point_rate = origin_rate + omega.cross(arm);
  out.angular_rate = omega;

  out.jacobian.setZero();
  out.jacobian_rate_times_v.setZero();
  for (std::size_t i = 0; i < path.size(); ++i) {
    const int j = path[i].joint;
    const Vec3& axis = out.joint_axis[i];
    if (model.joints[j].type == JointType::revolute)
      out.jacobian.col(j) << axis.cross(out.point - out.joint_point[i]), axis;
    else
      out.jacobian.col(j) << axis, Vec3::Zero();
    if (v) out.jacobian_rate_times_v += (*v)[j] * jacobian_rate_column(model, path[i], i, out);
  }
}

void spatial_jacobian_rate(const Model& model, const Path& path, const SpatialPathKinematics& walk,
                           Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> jacobian_rate) {
  jacobian_rate.setZero();
  for (std::size_t i = 0; i < path.size(); ++i)
    jacobian_rate.col(path[i].joint) = jacobian_rate_column(model, path[i], i, walk);
}

void spatial_jacobian_derivative(const Model& model, const Path& path, const SpatialPathKinematics& walk,
                                 Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> jacobian_derivative) {
  const int nq = model.nq();
  jacobian_derivative.setZero();
  // Column j is (a_j x (x - o_j), a_j) for a revolute joint, (a_j, 0) for a
  // prismatic one. The point x moves with every joint of the path; the
  // joint point o_j and the axis a_j only with the joints before j.
  for (std::size_t a = 0; a < path.size(); ++a) {
    const int j = path[a].joint;
    const Vec3& axis = walk.joint_axis[a];
    const bool revolute = model.joints[j].type == JointType::revolute;
    for (std::size_t b = 0; b < path.size(); ++b) {
      const int k = path[b].joint;
      const bool k_turns = model.joints[k].type == JointType::revolute;
      const Vec3& axis_k = walk.joint_axis[b];
      const Vec3 axis_change = (b < a && k_turns) ? Vec3(axis_k.cross(axis)) : Vec3::Zero();
      auto column = jacobian_derivative.col(j * nq + k);
      if (!revolute) {
        column.head<3>() = axis_change;
        continue;
      }
      Vec3 lever_change = walk.jacobian.col(k).head<3>();
      if (b < a) {
        lever_change -= k_turns ? Vec3(axis_k.cross(walk.joint_point[a] - walk.joint_point[b])) : axis_k;
      }
      column.head<3>() = axis_change.cross(walk.point - walk.joint_point[a]) + axis.cross(lever_change);
      column.tail<3>() = axis_change;
    }
  }
}

}  // namespace kinoatlas
