#pragma once
/// @file
/// A model as an MJCF file (docs/MJCF.md): what load_model reads back as
/// the same mechanism, and MuJoCo simulates.

#include <kinoatlas/model/model.hpp>

#include <string>

namespace kinoatlas {

/// MJCF of `model` with its names: the spanning tree of the MuJoCo engine
/// (docs/EXECUTION.md) posed at `pose`, each joint's ref its value there (so
/// that MuJoCo's qpos is q), each cut joint as connects compiled at that
/// pose (one in the plane, two along the axis in space), motors of gear 1
/// whose ctrlrange is the effort limit, joint ranges and damping, the end
/// effector as a site, and velocity limits, the coordinates' order, the
/// working mode and the cut joints' damping and ranges as kinoatlas:
/// custom fields. Throws InputError (field "pose") when `pose` is not a
/// configuration that closes the loops to 1e-9 m, or when the model has
/// what MJCF cannot carry (a link named "world", a joint name with a
/// space, an actuated or prismatic joint that would have to be cut), or
/// when this build has no MuJoCo.
std::string model_mjcf(const Model& model, const VecX& pose);

}  // namespace kinoatlas
