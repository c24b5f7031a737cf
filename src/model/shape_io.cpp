#include "model/shape_io.hpp"

#include <fmt/format.h>

namespace kinoatlas::detail {

Vec3 read_vec3(const YamlFields& in, const YAML::Node& node, const std::string& field) {
  if (node.IsSequence() && node.size() == 2) {
    const Vec2 v = in.vec2(node, field);
    return Vec3(v.x(), v.y(), 0.0);
  }
  if (node.IsSequence() && node.size() == 3) return in.vector(node, field, 3);
  in.fail(node, field, "expected 2 numbers [x, y] (z = 0) or 3 [x, y, z]");
}

namespace {

std::vector<std::string> keys(std::vector<std::string> own, const std::vector<std::string>& extra) {
  own.insert(own.end(), extra.begin(), extra.end());
  return own;
}

// A box's edge lengths: [sx, sy] (planar, z extent kPlanarBoxThickness) or [sx, sy, sz].
Vec3 read_size(const YamlFields& in, const YAML::Node& node, const std::string& field) {
  in.require_sequence(node, field);
  if (node.size() != 2 && node.size() != 3) in.fail(node, field, "expected 2 edge lengths [sx, sy] or 3 [sx, sy, sz]");
  Vec3 size(0.0, 0.0, kPlanarBoxThickness);
  for (std::size_t i = 0; i < node.size(); ++i) size[i] = in.positive(node[i], index_field(field, i));
  return size;
}

}  // namespace

Shape read_shape(const YamlFields& in, const YAML::Node& node, const std::string& field, const PointReader& point,
                 const std::vector<std::string>& extra_keys) {
  in.require_map(node, field);
  const std::string kind = in.text(in.require(node, "shape", field), sub_field(field, "shape"));
  auto positive = [&](const char* key) { return in.positive(in.require(node, key, field), sub_field(field, key)); };
  auto at = [&](const char* key) { return point(in.require(node, key, field), sub_field(field, key)); };
  if (kind == "capsule") {
    in.allow_only(node, keys({"shape", "from", "to", "radius"}, extra_keys), field);
    return capsule(at("from"), at("to"), positive("radius"));
  }
  if (kind == "sphere") {
    in.allow_only(node, keys({"shape", "center", "radius"}, extra_keys), field);
    return sphere(at("center"), positive("radius"));
  }
  if (kind == "box") {
    in.allow_only(node, keys({"shape", "center", "size", "angle"}, extra_keys), field);
    const double angle = node["angle"] ? in.number(node["angle"], sub_field(field, "angle")) : 0.0;
    return box(at("center"), read_size(in, in.require(node, "size", field), sub_field(field, "size")), angle);
  }
  if (kind == "cylinder") {
    in.allow_only(node, keys({"shape", "center", "axis", "radius", "length"}, extra_keys), field);
    Vec3 axis = Vec3::UnitZ();
    if (const YAML::Node a = node["axis"]) {
      axis = read_vec3(in, a, sub_field(field, "axis"));
      if (axis.norm() < 1e-9) in.fail(a, sub_field(field, "axis"), "must not be the zero vector");
    }
    return cylinder(at("center"), axis, positive("radius"), positive("length"));
  }
  in.fail(node["shape"], sub_field(field, "shape"),
          fmt::format("unknown shape '{}' (capsule, box, sphere or cylinder)", kind));
}

}  // namespace kinoatlas::detail
