#pragma once
// MuJoCo as a SimulatedRobot (internal; through make_simulated_robot("mujoco")).

#include <kinoatlas/execution/simulated_robot.hpp>

namespace kinoatlas::detail {

// Throws InputError (naming the model file) for a mechanism MuJoCo's
// equality constraints cannot close: an actuated or prismatic joint that
// must be cut to make the spanning tree.
// Link shapes and obstacles become geoms; only the work cell's checked
// pairs can touch (explicit contact pairs, every geom's contype 0).
std::unique_ptr<SimulatedRobot> make_mujoco_robot(const Model& model, const std::vector<Obstacle>& obstacles = {},
                                                  const CollisionSettings& collisions = {});

// The model as an MJCF file for users, posed at `pose` (see model_mjcf).
std::string mujoco_model_xml(const Model& model, const VecX& pose);

// The MJCF text of the model as the engine simulates it.
std::string mujoco_xml(const Model& model, const std::vector<Obstacle>& obstacles = {},
                       const CollisionSettings& collisions = {});

}  // namespace kinoatlas::detail
