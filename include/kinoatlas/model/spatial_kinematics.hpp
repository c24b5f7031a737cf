#pragma once
/// @file
/// Spatial kinematics along a path of joints: walk_path in SE(3).
///
/// The same walk as the planar one (model/kinematics.hpp) for spatial
/// models: where a point on the path's last link ends up, the last link's
/// rotation, their derivatives with respect to every coordinate (a 6 x nq
/// Jacobian: rows 0-2 the point's velocity, rows 3-5 the angular velocity,
/// both in the frame of the path's first link), the velocity-product term
/// d/dt(J) v and, on request, the Jacobian's derivatives. Frames: the walk
/// starts at the identity frame of the path's first link.

#include <kinoatlas/model/model.hpp>

#include <vector>

namespace kinoatlas {

using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

/// Scratch and results of one walk, sized once for a model (no allocation in
/// walk_spatial_path).
struct SpatialPathKinematics {
  explicit SpatialPathKinematics(const Model& model);

  Vec3 point = Vec3::Zero();  ///< the point at the end of the walk
  Vec3 point_rate = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();  ///< of the last link
  Vec3 angular_rate = Vec3::Zero();
  Mat6X jacobian;                             ///< d(point)/dq over the angular Jacobian
  Vec6 jacobian_rate_times_v = Vec6::Zero();  ///< d/dt(J) v

  /// Per step of the walk: where the joint is and how it moves, its axis
  /// signed by the walking direction (a revolute joint turns the link entered
  /// by q about it; a prismatic one slides it along), and the angular rate of
  /// the link it leaves.
  std::vector<Vec3> joint_point, joint_point_rate, joint_axis, leaving_angular_rate;
};

/// Walks `path` at (q, v) and ends at `local_point`, given in the frame of
/// the path's last link. Velocity terms (rates, jacobian_rate_times_v) are
/// filled only when `v` is non-null.
void walk_spatial_path(const Model& model, const Path& path, const Vec3& local_point, const VecX& q, const VecX* v,
                       SpatialPathKinematics& out);

/// After walk_spatial_path with velocities: d/dt of the walk's Jacobian
/// (6 x nq), column by column, the time derivative of each joint's axis and
/// lever. jacobian_rate * v is jacobian_rate_times_v.
void spatial_jacobian_rate(const Model& model, const Path& path, const SpatialPathKinematics& walk,
                           Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> jacobian_rate);

/// After walk_spatial_path: column j*nq + k of `jacobian_derivative`
/// (6 x nq*nq) is d(column j of the Jacobian)/dq_k. Its top rows are the
/// point's second derivatives; the bottom rows are the angular Jacobian's
/// derivatives (not a Hessian: angles in space are not coordinates).
void spatial_jacobian_derivative(const Model& model, const Path& path, const SpatialPathKinematics& walk,
                                 Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> jacobian_derivative);

}  // namespace kinoatlas
