#pragma once
// The mechanism as MuJoCo's MJCF (internal): a spanning tree of hinge
// (slide) joints and balls, every other joint cut as connects; masses and
// inertias from the model. The engine (mujoco_robot.cpp) simulates its
// text; `model_mjcf` writes it for users.

#include <kinoatlas/collision/work_cell.hpp>
#include <kinoatlas/model/model.hpp>

#include "spherical_joint.hpp"

#include <string>
#include <vector>

namespace kinoatlas::detail {

// s: each step of the engine runs MuJoCo's internal steps of at most this;
// the connects' time constant is two of them.
inline constexpr double kMaxTimestep = 2.5e-4;

// The joints of a spanning tree (actuated first, so that every actuator is
// a MuJoCo joint) and the cut joints that close the loops. The engine's
// tree writes each spherical joint as one ball (without its cross links);
// a cut one is one connect, a point held together.
struct Tree {
  std::vector<bool> in_tree;  // MuJoCo hinges and slides
  std::vector<int> cut;
  std::vector<int> walked_backwards;  // tree joints whose child is the body nearer the base
  std::vector<SphericalJoint> spherical;
  std::vector<bool> ball_in_tree;           // of each spherical joint; else it is cut
  std::vector<bool> ball_walked_backwards;  // of each ball in the tree: its child is the body nearer the base
};

Tree spanning_tree(const Model& model, bool balls);

// The equality connects that close the cut joints: a connect holds one
// point of the two links together; in the plane that is a hinge, in space
// a second one along the axis makes it one.
struct Connect {
  int joint;            // the cut joint
  bool second = false;  // a spatial hinge's connect along its axis
  int parent, child;
  Vec3 parent_anchor, child_anchor;  // in each link's frame
};

std::vector<Connect> connects(const Model& model, const Tree& tree);

// The engine's MJCF text of the tree, the obstacles and the contact pairs,
// its bodies, joints and geoms named by index (no text of the model file
// reaches it).
std::string engine_xml(const Model& model, const Tree& tree, const std::vector<Obstacle>& obstacles,
                       const std::vector<EntityPair>& pairs);
std::string engine_body_name(int link);
std::string engine_joint_name(int joint);

// The shapes of a scene entity (a link's, or an obstacle's one).
std::string geom_name(int entity, std::size_t shape);

}  // namespace kinoatlas::detail
