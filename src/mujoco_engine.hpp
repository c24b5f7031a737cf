#pragma once
// MuJoCo as a PhysicsEngine (internal; through make_engine("mujoco")).

#include <kinoatlas/engine.hpp>

namespace kinoatlas::detail {

// Throws InputError (naming the model file) for a mechanism MuJoCo's
// equality constraints cannot close: an actuated or prismatic joint that
// must be cut to make the spanning tree.
std::unique_ptr<PhysicsEngine> make_mujoco_engine(const Model& model);

// The MJCF text of the model (for users who want to look at it).
std::string mujoco_xml(const Model& model);

}  // namespace kinoatlas::detail
