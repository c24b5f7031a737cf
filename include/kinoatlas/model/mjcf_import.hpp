#pragma once
/// @file
/// Robot models from MJCF (docs/MJCF.md): the file is read by MuJoCo's own
/// parser and compiler (mj_loadXML), and the compiled model (masses,
/// inertias about the centres of mass, joint axes and anchors, connect
/// constraints, motors) becomes a kinoatlas model file's text, which
/// parse_model reads as any other. load_model takes a `.xml` path this way.

#include <string>

namespace kinoatlas {

/// Whether this build reads MJCF (it is built with MuJoCo).
bool mjcf_available();

/// The model format's YAML text of an MJCF file. Throws InputError naming
/// the file and the element for what kinoatlas does not have (ball and free
/// joints, tendons, weld and joint equalities, contact pairs, armature,
/// friction loss, springs, actuators other than motors on a joint, geoms
/// other than capsules, spheres, cylinders and boxes), never dropping it.
std::string mjcf_model_yaml(const std::string& path);

}  // namespace kinoatlas
