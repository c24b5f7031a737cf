#pragma once
// Reading one shape of collision geometry (docs/COLLISIONS.md): shared by
// the model reader (link shapes, whose points may be named link points) and
// the problem reader (obstacles, in world coordinates).

#include "core/yaml_fields.hpp"

#include <kinoatlas/model/shape.hpp>

#include <functional>
#include <string>
#include <vector>

namespace kinoatlas::detail {

// Reads a POINT field: a vector of 2 numbers (z = 0) or 3, or whatever else
// the owner accepts (a named link point).
using PointReader = std::function<Vec3(const YAML::Node& node, const std::string& field)>;

// [x, y] (z = 0) or [x, y, z].
Vec3 read_vec3(const YamlFields& in, const YAML::Node& node, const std::string& field);

// The shape described by map `node` ({shape: capsule | box | sphere |
// cylinder, ...}); `extra_keys` are the owner's own keys in the same map
// (an obstacle's name).
Shape read_shape(const YamlFields& in, const YAML::Node& node, const std::string& field, const PointReader& point,
                 const std::vector<std::string>& extra_keys = {});

}  // namespace kinoatlas::detail
