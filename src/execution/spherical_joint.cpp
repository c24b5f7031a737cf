#include <kinoatlas/core/angle.hpp>

#include "spherical_joint.hpp"

#include <cmath>
#include <numbers>

namespace kinoatlas::detail {

namespace {

// Axes this close to orthogonal (|dot|) make a spherical joint's angles a
// rotation's Euler angles about them.
constexpr double kOrthogonal = 1e-9;

bool is_cross(const Model& model, int link) {
  for (const Body& b : model.bodies)
    if (b.link == link) return false;
  if (!model.links[link].shapes.empty()) return false;
  int joints = 0;
  for (const Joint& j : model.joints) joints += (j.parent == link) + (j.child == link);
  return joints == 2;
}

// The joint whose parent is `link`, -1 when none is.
int joint_from(const Model& model, int link) {
  for (int k = 0; k < model.nq(); ++k)
    if (model.joints[k].parent == link) return k;
  return -1;
}

Mat3 turn(const Joint& j, double q) { return Eigen::AngleAxisd(q, j.axis).toRotationMatrix(); }

// The axes as the columns of a rotation (the third one's sign flipped when
// they are left-handed) and that sign.
Mat3 frame(const Model& model, const SphericalJoint& s, double& sign) {
  Mat3 m;
  for (int i = 0; i < 3; ++i) m.col(i) = model.joints[s.joints[i]].axis;
  sign = m.determinant() > 0 ? 1.0 : -1.0;
  m.col(2) *= sign;
  return m;
}

}  // namespace

std::vector<SphericalJoint> spherical_joints(const Model& model) {
  std::vector<SphericalJoint> out;
  if (!model.spatial) return out;
  for (int k = 0; k < model.nq(); ++k) {
    const Joint& first = model.joints[k];
    if (first.type != JointType::revolute || !is_cross(model, first.child) || !first.child_point.isZero()) continue;
    const int second = joint_from(model, first.child);
    if (second < 0 || model.joints[second].type != JointType::revolute) continue;
    const Joint& b = model.joints[second];
    if (!is_cross(model, b.child) || !b.parent_point.isZero() || !b.child_point.isZero()) continue;
    const int third = joint_from(model, b.child);
    if (third < 0 || model.joints[third].type != JointType::revolute) continue;
    const Joint& c = model.joints[third];
    if (!c.parent_point.isZero() || first.actuated || b.actuated || c.actuated) continue;
    if (std::abs(first.axis.dot(b.axis)) > kOrthogonal || std::abs(first.axis.dot(c.axis)) > kOrthogonal ||
        std::abs(b.axis.dot(c.axis)) > kOrthogonal)
      continue;
    out.push_back({{k, second, third},
                   first.parent,
                   c.child,
                   first.parent_point,
                   c.child_point,
                   std::max({first.damping, b.damping, c.damping})});
  }
  return out;
}

Mat3 spherical_rotation(const Model& model, const SphericalJoint& s, const VecX& q) {
  Mat3 r = Mat3::Identity();
  for (int j : s.joints) r = r * turn(model.joints[j], q[j]);
  return r;
}

Mat3 spherical_rate_map(const Model& model, const SphericalJoint& s, const VecX& q) {
  Mat3 map, r = Mat3::Identity();
  for (int i = 0; i < 3; ++i) {
    const Joint& j = model.joints[s.joints[i]];
    map.col(i) = r * j.axis;
    r = r * turn(j, q[s.joints[i]]);
  }
  return map;
}

void set_spherical_angles(const Model& model, const SphericalJoint& s, const Mat3& turn, VecX& q) {
  // In the axes' frame M the turns are about x, y and z: M^T R M = Rx(a) Ry(b) Rz(c).
  double sign = 1.0;
  const Mat3 m = frame(model, s, sign);
  const Mat3 r = m.transpose() * turn * m;
  const double a = std::atan2(-r(1, 2), r(2, 2)), b = std::atan2(r(0, 2), std::hypot(r(1, 2), r(2, 2))),
               c = std::atan2(-r(0, 1), r(0, 0));
  const double pi = std::numbers::pi;
  const std::array<Vec3, 2> branches{Vec3(a, b, c), Vec3(a + pi, pi - b, c + pi)};
  const Vec3 now(q[s.joints[0]], q[s.joints[1]], sign * q[s.joints[2]]);
  auto gap = [&](const Vec3& x) {
    double sum = 0.0;
    for (int i = 0; i < 3; ++i) sum += std::abs(wrap_angle(x[i] - now[i]));
    return sum;
  };
  const Vec3& best = gap(branches[0]) <= gap(branches[1]) ? branches[0] : branches[1];
  for (int i = 0; i < 3; ++i) {
    const double value = now[i] + wrap_angle(best[i] - now[i]);
    q[s.joints[i]] = i == 2 ? sign * value : value;
  }
}

}  // namespace kinoatlas::detail
