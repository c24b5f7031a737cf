#pragma once
/// @file
/// Planar kinematics along a path of joints (spatial models:
/// model/spatial_kinematics.hpp).
///
/// Both the loop-closure equations and the link poses used by the dynamics are
/// "walk a path of joints and see where a point ends up". walk_path does that
/// walk once and gives the point, its angle, their derivatives with respect to
/// every coordinate (a 3 x nq Jacobian with rows x, y, angle), the
/// velocity-product term d/dt(J) v, and on request the second derivatives.
/// Frames: the walk starts at the identity frame of the path's first link.

#include <kinoatlas/model/model.hpp>

#include <vector>

namespace kinoatlas {

using Mat3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;

inline Vec2 perp(const Vec2& a) { return Vec2(-a.y(), a.x()); }  // z x a

/// Scratch and results of one walk. Sized once for a model (no allocation in
/// walk_path).
struct PathKinematics {
  explicit PathKinematics(const Model& model);

  Vec2 point{0.0, 0.0};  ///< the point at the end of the walk
  Vec2 point_rate{0.0, 0.0};
  double angle = 0.0;  ///< orientation of the last link (counter-clockwise)
  double angular_rate = 0.0;
  Mat3X jacobian;                             ///< d(x, y, angle)/dq
  Vec3 jacobian_rate_times_v{0.0, 0.0, 0.0};  ///< d/dt(J) v

  /// Per step of the walk: where the joint is, how it moves, the slide axis
  /// (prismatic) and the angular rate of the link it leaves.
  std::vector<Vec2> joint_point, joint_point_rate, slide_axis;
  std::vector<double> leaving_angular_rate;

  /// The rotation entered at each step, with the angle it was made for.
  /// Walks from the base along one spanning tree share their first steps
  /// (a body's path, its parent's, a loop through it), so a walk that reaches
  /// the same angle at the same step reuses the rotation: a sine and a cosine
  /// fewer, and the same numbers bit for bit.
  std::vector<double> step_angle;
  std::vector<Mat2> step_rotation;
};

/// Walks `path` at (q, v) and ends at `local_point`, given in the frame of the
/// path's last link (z = 0 in a planar model). Velocity terms (rates, jacobian_rate_times_v) are filled
/// only when `v` is non-null.
void walk_path(const Model& model, const Path& path, const Vec3& local_point, const VecX& q, const VecX* v,
               PathKinematics& out);

/// The rate of the walk's (x, y) Jacobian after walk_path at (q, v):
/// d/dt(J) in `rate` (2 x nq), from the joint points' rates (O(path), where
/// path_hessian's contraction with v is O(path^2)).
void path_jacobian_rate(const Model& model, const Path& path, const PathKinematics& walk,
                        Eigen::Ref<Eigen::Matrix<double, 2, Eigen::Dynamic>> rate);

/// Second derivatives of the walk's (x, y) after walk_path: column j*nq + k of
/// `hessian` (2 x nq*nq) is d^2 (x, y) / dq_j dq_k. The angle is linear in q,
/// so its second derivatives are zero and not stored.
void path_hessian(const Model& model, const Path& path, const PathKinematics& walk,
                  Eigen::Ref<Eigen::Matrix<double, 2, Eigen::Dynamic>> hessian);

/// World position of a point fixed on a link (tree path from the base).
Vec2 link_point_position(const Model& model, int link, const Vec3& local_point, const VecX& q, PathKinematics& scratch);

}  // namespace kinoatlas
