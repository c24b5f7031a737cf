#include <kinoatlas/model/shape.hpp>

#include <cmath>

namespace kinoatlas {

const char* to_string(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::capsule:
      return "capsule";
    case ShapeKind::box:
      return "box";
    case ShapeKind::sphere:
      return "sphere";
    case ShapeKind::cylinder:
      return "cylinder";
  }
  return "?";
}

double Shape::reach() const {
  const double centre = center().norm();
  switch (kind) {
    case ShapeKind::capsule:
      return centre + 0.5 * length + radius;
    case ShapeKind::box:
      return centre + 0.5 * size.norm();
    case ShapeKind::sphere:
      return centre + radius;
    case ShapeKind::cylinder:
      return centre + std::hypot(0.5 * length, radius);
  }
  return centre;
}

std::string shape_problem(const Shape& s) {
  if (!s.pose.matrix().allFinite()) return "its position and orientation must be finite";
  auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  switch (s.kind) {
    case ShapeKind::capsule:
      if (!positive(s.radius)) return "radius must be positive";
      if (!(std::isfinite(s.length) && s.length >= 0.0)) return "length must not be negative";
      return "";
    case ShapeKind::box:
      if (!(positive(s.size.x()) && positive(s.size.y()) && positive(s.size.z()))) return "size must be positive";
      return "";
    case ShapeKind::sphere:
      return positive(s.radius) ? "" : "radius must be positive";
    case ShapeKind::cylinder:
      if (!positive(s.radius)) return "radius must be positive";
      return positive(s.length) ? "" : "length must be positive";
  }
  return "unknown shape";
}

namespace {

// A rotation taking z to the unit of `axis` (any one will do: the shapes
// it is used for are symmetric about their axis).
Eigen::Matrix3d z_to(const Vec3& axis) {
  return Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis.normalized()).toRotationMatrix();
}

}  // namespace

Shape capsule(const Vec3& a, const Vec3& b, double radius) {
  Shape s;
  s.kind = ShapeKind::capsule;
  s.radius = radius;
  s.length = (b - a).norm();
  s.pose.translation() = 0.5 * (a + b);
  if (s.length > 0.0) s.pose.linear() = z_to(b - a);
  return s;
}

Shape sphere(const Vec3& center, double radius) {
  Shape s;
  s.kind = ShapeKind::sphere;
  s.radius = radius;
  s.pose.translation() = center;
  return s;
}

Shape box(const Vec3& center, const Vec3& size, double angle) {
  Shape s;
  s.kind = ShapeKind::box;
  s.size = size;
  s.pose.translation() = center;
  s.pose.linear() = Eigen::AngleAxisd(angle, Vec3::UnitZ()).toRotationMatrix();
  return s;
}

Shape cylinder(const Vec3& center, const Vec3& axis, double radius, double length) {
  Shape s;
  s.kind = ShapeKind::cylinder;
  s.radius = radius;
  s.length = length;
  s.pose.translation() = center;
  s.pose.linear() = z_to(axis);
  return s;
}

}  // namespace kinoatlas
