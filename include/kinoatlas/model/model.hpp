#pragma once
// The immutable description of a planar closed-chain mechanism.
//
// A Model is built once (usually by load_model) and never changes; every
// algorithm takes it by const reference together with a data struct that
// holds the scratch memory (ClosureData, DynamicsData, ...). Coordinates q are the joint
// variables in the order the joints are listed in the file; the paper's
// partition q = (a, r) is kept as two index lists (actuated, unactuated).

#include <kinoatlas/core/types.hpp>
#include <kinoatlas/model/shape.hpp>

#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace kinoatlas {

enum class JointType { revolute, prismatic };

struct Link {
  std::string name;
  double mass = 0.0;     // kg
  Vec2 com{0.0, 0.0};    // centre of mass in the link frame, m
  double inertia = 0.0;  // about the centre of mass, kg m^2
  std::vector<Shape> shapes;  // collision geometry in the link frame (may be empty)
};

// A rigid mass element fixed on a link: every link's own mass and every load.
// Dynamics sums over bodies, so a load is just one more body.
struct Body {
  std::string name;
  int link = 0;
  double mass = 0.0;
  Vec2 com{0.0, 0.0};    // in the link frame
  double inertia = 0.0;  // about its own centre of mass
};

struct Joint {
  std::string name;  // also the name of its coordinate
  JointType type = JointType::revolute;
  int parent = 0;    // link index; 0 is the fixed base
  int child = 0;
  Vec2 parent_point{0.0, 0.0};  // joint location in the parent frame
  Vec2 child_point{0.0, 0.0};   // joint location in the child frame
  // Revolute: +1 when the axis is +z (positive q turns the child
  // counter-clockwise relative to the parent), -1 for -z.
  double axis_sign = 1.0;
  // Prismatic: unit slide direction in the parent frame (child frame keeps
  // the parent's orientation).
  Vec2 direction{1.0, 0.0};
  double damping = 0.0;                // viscous, N m s (or N s/m)
  double velocity_limit = 0.0;         // |dq/dt| bound, > 0
  std::optional<double> lower, upper;  // optional position limits
  bool actuated = false;
  double effort_limit = 0.0;           // |u| bound when actuated
};

// A joint coordinate (or a difference of two) as an angle means it: wrapped
// to [-pi, pi] for a revolute joint, unchanged for a prismatic one.
inline double wrapped(const Joint& joint, double value) {
  return joint.type == JointType::revolute ? std::remainder(value, 2.0 * std::numbers::pi) : value;
}

// One step along a kinematic path: cross `joint` from its parent to its child
// (direction = +1) or from its child to its parent (direction = -1).
struct PathStep {
  int joint = 0;
  int direction = 1;
};
using Path = std::vector<PathStep>;

struct EndEffector {
  int link = 0;
  Vec2 point{0.0, 0.0};  // in the link frame
};

struct Model {
  std::string name;
  std::string source;  // file it was read from ("" when built in code)
  Vec2 gravity{0.0, -9.80665};

  std::vector<Link> links;    // links[0] is the fixed base
  std::vector<Joint> joints;  // joints[i] owns coordinate q[i]
  std::vector<Body> bodies;

  // Each loop walks a cycle of joints and returns to the link it started
  // from; its closure equations say that walking it is the identity motion.
  std::vector<Path> loops;
  // The spanning-tree path from the base to every link (empty for the base).
  std::vector<Path> link_paths;

  std::vector<int> actuated;    // coordinate indices of a, in the order of u
  std::vector<int> unactuated;  // coordinate indices of r
  std::optional<EndEffector> end_effector;
  // Coordinates whose signs (angles wrapped to (-pi, pi]) name the working
  // mode, the inverse-kinematics branch (five-bar: the elbows q2, q4).
  // Empty: the whole configuration space is one mode.
  std::vector<int> working_mode;

  int nq() const { return static_cast<int>(joints.size()); }
  int na() const { return static_cast<int>(actuated.size()); }
  int ne() const { return 3 * static_cast<int>(loops.size()); }  // rows of Phi
  int dof() const { return nq() - ne(); }                         // d_C

  std::vector<std::string> coordinate_names() const;
  std::vector<std::string> actuated_names() const;
  int link_index(const std::string& name) const;   // -1 when absent
  int joint_index(const std::string& name) const;  // -1 when absent
};

// The effort limits of the actuated coordinates, in the order of u.
inline VecX effort_limits(const Model& model) {
  VecX limits(model.na());
  for (int a = 0; a < model.na(); ++a) limits[a] = model.joints[model.actuated[a]].effort_limit;
  return limits;
}

}  // namespace kinoatlas
