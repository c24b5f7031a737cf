#pragma once
/// @file
/// The solid shapes of collision geometry: a link's (in its frame) or an
/// obstacle's (in the world frame). Shapes are 3-D; a planar mechanism lives
/// in the plane z = 0, and what a shape occupies there is its cut by that
/// plane (docs/COLLISIONS.md). Capsules and cylinders run along their own z
/// axis, boxes have their edges along their own axes.

#include <kinoatlas/core/types.hpp>

#include <Eigen/Geometry>

#include <string>

namespace kinoatlas {

enum class ShapeKind { capsule, box, sphere, cylinder };

const char* to_string(ShapeKind kind);

/// The z extent given to a box whose size is a 2-vector (a planar box): any
/// positive value cuts the plane z = 0 in the same rectangle.
inline constexpr double kPlanarBoxThickness = 1.0;

struct Shape {
  ShapeKind kind = ShapeKind::sphere;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< the shape's frame in its owner's
  double radius = 0.0;                                     ///< capsule, sphere, cylinder
  double length = 0.0;       ///< capsule: between its end centres (>= 0); cylinder: its height
  Vec3 size{0.0, 0.0, 0.0};  ///< box: edge lengths

  Vec3 center() const { return pose.translation(); }
  Vec3 axis() const { return pose.linear().col(2); }
  /// Distance from the owner's frame origin to the farthest point of the
  /// shape: what bounds the speed of its points (docs/COLLISIONS.md).
  double reach() const;
};

/// Why a shape is not a solid, or "": dimensions must be finite and
/// positive (a capsule's length may be 0: a ball), the pose finite.
std::string shape_problem(const Shape& shape);

/// A capsule from a to b (a segment swept by a ball of `radius`).
Shape capsule(const Vec3& a, const Vec3& b, double radius);
Shape sphere(const Vec3& center, double radius);
/// A box of edge lengths `size`, turned by `angle` (rad) about z.
Shape box(const Vec3& center, const Vec3& size, double angle);
/// A cylinder of `length` centred at `center` along the unit of `axis`.
Shape cylinder(const Vec3& center, const Vec3& axis, double radius, double length);

}  // namespace kinoatlas
