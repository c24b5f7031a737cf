#pragma once
// A spherical joint as one ball (internal; for the MuJoCo engine). A model
// file's `spherical` joint is three revolute joints through one point with
// massless, shapeless cross links between them and mutually orthogonal
// axes (docs/MODEL_FORMAT.md); MuJoCo simulates it as one `ball` joint,
// without the cross links. These convert between the three angles and
// rates and the child's orientation and angular velocity relative to the
// parent.

#include <kinoatlas/model/model.hpp>

#include <array>
#include <vector>

namespace kinoatlas::detail {

struct SphericalJoint {
  std::array<int, 3> joints{};  // parent -> cross -> cross -> child
  int parent = 0, child = 0;    // links
  Vec3 parent_point = Vec3::Zero(), child_point = Vec3::Zero();
  double damping = 0.0;  // the largest of the three: 0 when none has any
};

// The model's spherical joints: every chain of three revolute joints of that
// form (none in a planar model).
std::vector<SphericalJoint> spherical_joints(const Model& model);

// The child's orientation relative to the parent at q: the three turns in
// order, each about its axis in its own parent's frame.
Mat3 spherical_rotation(const Model& model, const SphericalJoint& s, const VecX& q);

// The map from the three rates to the child's angular velocity relative to
// the parent, in the parent's axes, at q: columns a1, R1 a2, R1 R2 a3.
Mat3 spherical_rate_map(const Model& model, const SphericalJoint& s, const VecX& q);

// Sets the three angles of q to those of the relative orientation `turn`,
// the branch and the multiples of 2 pi nearest to the angles q holds.
void set_spherical_angles(const Model& model, const SphericalJoint& s, const Mat3& turn, VecX& q);

}  // namespace kinoatlas::detail
