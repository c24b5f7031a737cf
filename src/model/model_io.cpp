#include <kinoatlas/model/model_io.hpp>

#include "core/yaml_fields.hpp"
#include "model/shape_io.hpp"

#include <fmt/format.h>

#include <deque>
#include <map>

namespace kinoatlas {

std::vector<std::string> Model::coordinate_names() const {
  std::vector<std::string> names;
  for (const auto& j : joints) names.push_back(j.name);
  return names;
}

std::vector<std::string> Model::actuated_names() const {
  std::vector<std::string> names;
  for (int i : actuated) names.push_back(joints[i].name);
  return names;
}

int Model::link_index(const std::string& name) const {
  for (std::size_t i = 0; i < links.size(); ++i)
    if (links[i].name == name) return static_cast<int>(i);
  return -1;
}

int Model::joint_index(const std::string& name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

namespace {

using detail::index_field;
using detail::sub_field;
using detail::YamlFields;

// Named geometry points of every link, for fields that accept a name.
using PointTable = std::vector<std::map<std::string, Vec2>>;

class ModelReader {
 public:
  ModelReader(const YAML::Node& root, const std::string& file) : root_(root), in_(file) {}

  Model read() {
    in_.allow_only(root_, {"name", "gravity", "base", "links", "joints", "loops", "loads",
                           "end_effector", "working_mode"},
                   "");
    model_.name = in_.text(in_.require(root_, "name", ""), "name");
    model_.source = in_.file();
    if (root_["gravity"]) model_.gravity = in_.vec2(root_["gravity"], "gravity");
    read_base();
    read_links();
    read_joints();
    read_loads();
    build_tree();
    read_loops();
    read_end_effector();
    read_working_mode();
    check_actuation();
    return model_;
  }

 private:
  void read_base() {
    Link base;
    base.name = "base";
    points_.emplace_back();
    if (const YAML::Node node = root_["base"]) {
      in_.require_map(node, "base");
      in_.allow_only(node, {"name", "points", "shapes"}, "base");
      if (node["name"]) base.name = in_.text(node["name"], "base.name");
      read_points(node, 0, "base");
    }
    model_.links.push_back(base);
    if (root_["base"]) read_shapes(root_["base"], 0, "base");
  }

  void read_points(const YAML::Node& link_node, int link, const std::string& field) {
    const YAML::Node points = link_node["points"];
    if (!points) return;
    in_.require_map(points, sub_field(field, "points"));
    for (const auto& entry : points) {
      const std::string name = entry.first.as<std::string>();
      points_[link][name] = in_.vec2(entry.second, sub_field(field, "points." + name));
    }
  }

  void read_links() {
    const YAML::Node links = in_.require(root_, "links", "");
    in_.require_sequence(links, "links");
    if (links.size() == 0) in_.fail(links, "links", "a model needs at least one moving link");
    for (std::size_t i = 0; i < links.size(); ++i) {
      const YAML::Node node = links[i];
      const std::string field = index_field("links", i);
      in_.require_map(node, field);
      in_.allow_only(node, {"name", "mass", "com", "inertia", "points", "shapes"}, field);
      Link link;
      link.name = in_.text(in_.require(node, "name", field), sub_field(field, "name"));
      if (model_.link_index(link.name) >= 0)
        in_.fail(node["name"], sub_field(field, "name"),
                 fmt::format("duplicate link name '{}'", link.name));
      link.mass = in_.non_negative(in_.require(node, "mass", field), sub_field(field, "mass"));
      link.inertia =
          in_.non_negative(in_.require(node, "inertia", field), sub_field(field, "inertia"));
      model_.links.push_back(link);
      points_.emplace_back();
      read_points(node, static_cast<int>(model_.links.size()) - 1, field);
      model_.links.back().com =
          point(in_.require(node, "com", field), static_cast<int>(model_.links.size()) - 1,
                sub_field(field, "com"));
      read_shapes(node, static_cast<int>(model_.links.size()) - 1, field);
      const Link& l = model_.links.back();
      model_.bodies.push_back({l.name, static_cast<int>(model_.links.size()) - 1, l.mass, l.com,
                               l.inertia});
    }
  }

  // A point given as [x, y] or as the name of one of the link's points.
  Vec2 point(const YAML::Node& node, int link, const std::string& field) const {
    if (node.IsScalar()) {
      const auto found = points_[link].find(node.Scalar());
      if (found == points_[link].end())
        in_.fail(node, field,
                 fmt::format("link '{}' has no point named '{}'", model_.links[link].name,
                             node.Scalar()));
      return found->second;
    }
    return in_.vec2(node, field);
  }

  // The link's collision geometry (docs/COLLISIONS.md), points in its frame.
  void read_shapes(const YAML::Node& link_node, int link, const std::string& field) {
    const YAML::Node shapes = link_node["shapes"];
    if (!shapes) return;
    const std::string list = sub_field(field, "shapes");
    in_.require_sequence(shapes, list);
    const detail::PointReader at = [&](const YAML::Node& node, const std::string& f) {
      if (node.IsScalar()) {
        const Vec2 p = point(node, link, f);
        return Vec3(p.x(), p.y(), 0.0);
      }
      return detail::read_vec3(in_, node, f);
    };
    for (std::size_t i = 0; i < shapes.size(); ++i)
      model_.links[link].shapes.push_back(detail::read_shape(in_, shapes[i], index_field(list, i), at));
  }

  int link_ref(const YAML::Node& node, const std::string& field) const {
    const std::string name = in_.text(node, field);
    const int index = model_.link_index(name);
    if (index < 0) in_.fail(node, field, fmt::format("unknown link '{}'", name));
    return index;
  }

  // The joint's kind and its axis (revolute) or slide direction (prismatic).
  void read_joint_type(const YAML::Node& node, const std::string& field, Joint& joint) {
    const std::string type =
        in_.text(in_.require(node, "type", field), sub_field(field, "type"));
    if (type == "revolute") {
      joint.type = JointType::revolute;
      if (node["direction"])
        in_.fail(node["direction"], sub_field(field, "direction"),
                 "a revolute joint has an axis, not a direction");
      const std::string axis =
          node["axis"] ? in_.text(node["axis"], sub_field(field, "axis")) : "+z";
      if (axis == "+z" || axis == "z") {
        joint.axis_sign = 1.0;
      } else if (axis == "-z") {
        joint.axis_sign = -1.0;
      } else {
        in_.fail(node["axis"], sub_field(field, "axis"),
                 fmt::format("a planar joint's axis is +z or -z, not '{}'", axis));
      }
    } else if (type == "prismatic") {
      joint.type = JointType::prismatic;
      const YAML::Node dir = in_.require(node, "direction", field);
      joint.direction = in_.vec2(dir, sub_field(field, "direction"));
      if (joint.direction.norm() < 1e-12)
        in_.fail(dir, sub_field(field, "direction"), "must not be the zero vector");
      joint.direction.normalize();
    } else {
      in_.fail(node["type"], sub_field(field, "type"),
               fmt::format("unknown joint type '{}' (revolute or prismatic)", type));
    }
  }

  void read_joints() {
    const YAML::Node joints = in_.require(root_, "joints", "");
    in_.require_sequence(joints, "joints");
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const YAML::Node node = joints[i];
      const std::string field = index_field("joints", i);
      in_.require_map(node, field);
      in_.allow_only(node,
                     {"name", "type", "axis", "direction", "parent", "parent_point", "child",
                      "child_point", "damping", "velocity_limit", "position_limits",
                      "actuated", "effort_limit"},
                     field);
      Joint joint;
      joint.name = in_.text(in_.require(node, "name", field), sub_field(field, "name"));
      if (model_.joint_index(joint.name) >= 0)
        in_.fail(node["name"], sub_field(field, "name"),
                 fmt::format("duplicate joint name '{}'", joint.name));
      read_joint_type(node, field, joint);
      joint.parent = link_ref(in_.require(node, "parent", field), sub_field(field, "parent"));
      joint.child = link_ref(in_.require(node, "child", field), sub_field(field, "child"));
      if (joint.parent == joint.child)
        in_.fail(node["child"], sub_field(field, "child"),
                 "a joint must connect two different links");
      joint.parent_point = point(in_.require(node, "parent_point", field), joint.parent,
                                 sub_field(field, "parent_point"));
      joint.child_point = point(in_.require(node, "child_point", field), joint.child,
                                sub_field(field, "child_point"));
      if (node["damping"])
        joint.damping = in_.non_negative(node["damping"], sub_field(field, "damping"));
      joint.velocity_limit = in_.positive(in_.require(node, "velocity_limit", field),
                                          sub_field(field, "velocity_limit"));
      if (const YAML::Node limits = node["position_limits"]) {
        const Vec2 range = in_.vec2(limits, sub_field(field, "position_limits"));
        if (range[0] >= range[1])
          in_.fail(limits, sub_field(field, "position_limits"),
                   "lower limit must be below the upper one");
        joint.lower = range[0];
        joint.upper = range[1];
      }
      if (node["actuated"]) joint.actuated = in_.boolean(node["actuated"], sub_field(field, "actuated"));
      if (joint.actuated) {
        joint.effort_limit = in_.positive(in_.require(node, "effort_limit", field),
                                          sub_field(field, "effort_limit"));
      } else if (node["effort_limit"]) {
        in_.fail(node["effort_limit"], sub_field(field, "effort_limit"),
                 "only an actuated joint has an effort limit (add 'actuated: true')");
      }
      model_.joints.push_back(joint);
      const int index = static_cast<int>(model_.joints.size()) - 1;
      (joint.actuated ? model_.actuated : model_.unactuated).push_back(index);
    }
    if (model_.joints.empty()) in_.fail(joints, "joints", "a model needs at least one joint");
  }

  void read_loads() {
    const YAML::Node loads = root_["loads"];
    if (!loads) return;
    in_.require_sequence(loads, "loads");
    for (std::size_t i = 0; i < loads.size(); ++i) {
      const YAML::Node node = loads[i];
      const std::string field = index_field("loads", i);
      in_.require_map(node, field);
      in_.allow_only(node, {"name", "link", "mass", "com", "inertia"}, field);
      Body body;
      body.name = node["name"] ? in_.text(node["name"], sub_field(field, "name"))
                               : fmt::format("load{}", i);
      body.link = link_ref(in_.require(node, "link", field), sub_field(field, "link"));
      if (body.link == 0)
        in_.fail(node["link"], sub_field(field, "link"), "a load on the fixed base has no effect");
      body.mass = in_.non_negative(in_.require(node, "mass", field), sub_field(field, "mass"));
      body.com = point(in_.require(node, "com", field), body.link, sub_field(field, "com"));
      body.inertia =
          node["inertia"] ? in_.non_negative(node["inertia"], sub_field(field, "inertia")) : 0.0;
      model_.bodies.push_back(body);
    }
  }

  // Breadth-first spanning tree from the base, joints taken in file order.
  void build_tree() {
    const std::size_t n = model_.links.size();
    model_.link_paths.assign(n, Path{});
    std::vector<bool> reached(n, false);
    reached[0] = true;
    std::deque<int> frontier{0};
    while (!frontier.empty()) {
      const int link = frontier.front();
      frontier.pop_front();
      for (std::size_t j = 0; j < model_.joints.size(); ++j) {
        const Joint& joint = model_.joints[j];
        int next = -1, direction = 0;
        if (joint.parent == link) next = joint.child, direction = 1;
        if (joint.child == link) next = joint.parent, direction = -1;
        if (next < 0 || reached[next]) continue;
        reached[next] = true;
        model_.link_paths[next] = model_.link_paths[link];
        model_.link_paths[next].push_back({static_cast<int>(j), direction});
        frontier.push_back(next);
      }
    }
    for (std::size_t l = 1; l < n; ++l)
      if (!reached[l])
        in_.fail(root_["links"][l - 1], index_field("links", l - 1),
                 fmt::format("link '{}' is not connected to the base by joints",
                             model_.links[l].name));
  }

  void read_loops() {
    const int cycles = static_cast<int>(model_.joints.size()) -
                       (static_cast<int>(model_.links.size()) - 1);
    const YAML::Node loops = root_["loops"];
    if (!loops) {
      if (cycles > 0)
        in_.fail(root_, "loops",
                 fmt::format("the joints form {} independent loop(s); list each as a cycle of "
                             "joint names",
                             cycles));
      return;
    }
    in_.require_sequence(loops, "loops");
    if (static_cast<int>(loops.size()) != cycles)
      in_.fail(loops, "loops",
               fmt::format("{} loop(s) listed, but the joints form {} independent loop(s)",
                           loops.size(), cycles));
    for (std::size_t l = 0; l < loops.size(); ++l)
      model_.loops.push_back(read_loop(loops[l], index_field("loops", l)));
  }

  Path read_loop(const YAML::Node& node, const std::string& field) const {
    in_.require_sequence(node, field);
    if (node.size() < 2) in_.fail(node, field, "a loop needs at least two joints");
    std::vector<int> joints;
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string name = in_.text(node[i], index_field(field, i));
      const int j = model_.joint_index(name);
      if (j < 0) in_.fail(node[i], index_field(field, i), fmt::format("unknown joint '{}'", name));
      for (int seen : joints)
        if (seen == j)
          in_.fail(node[i], index_field(field, i),
                   fmt::format("joint '{}' appears twice in the loop", name));
      joints.push_back(j);
    }
    // Start on the end of the first joint that the second joint does not share.
    const Joint& first = model_.joints[joints[0]];
    const Joint& second = model_.joints[joints[1]];
    const bool child_shared = first.child == second.parent || first.child == second.child;
    const int start = child_shared ? first.parent : first.child;
    Path path;
    int at = start;
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const Joint& joint = model_.joints[joints[i]];
      if (joint.parent == at) {
        path.push_back({joints[i], 1});
        at = joint.child;
      } else if (joint.child == at) {
        path.push_back({joints[i], -1});
        at = joint.parent;
      } else {
        in_.fail(node[i], index_field(field, i),
                 fmt::format("joint '{}' does not touch link '{}', where the loop has arrived",
                             joint.name, model_.links[at].name));
      }
    }
    if (at != start)
      in_.fail(node, field,
               fmt::format("the loop ends at link '{}' instead of returning to '{}'",
                           model_.links[at].name, model_.links[start].name));
    return path;
  }

  void read_end_effector() {
    const YAML::Node node = root_["end_effector"];
    if (!node) return;
    in_.require_map(node, "end_effector");
    in_.allow_only(node, {"link", "point"}, "end_effector");
    EndEffector ee;
    ee.link = link_ref(in_.require(node, "link", "end_effector"), "end_effector.link");
    ee.point = point(in_.require(node, "point", "end_effector"), ee.link, "end_effector.point");
    model_.end_effector = ee;
  }

  void read_working_mode() {
    const YAML::Node node = root_["working_mode"];
    if (!node) return;
    in_.require_sequence(node, "working_mode");
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string field = index_field("working_mode", i);
      const std::string name = in_.text(node[i], field);
      const int j = model_.joint_index(name);
      if (j < 0) in_.fail(node[i], field, fmt::format("unknown joint '{}'", name));
      for (int seen : model_.working_mode)
        if (seen == j) in_.fail(node[i], field, fmt::format("joint '{}' is listed twice", name));
      model_.working_mode.push_back(j);
    }
    if (model_.working_mode.size() > 8)
      in_.fail(node, "working_mode", "at most 8 coordinates (256 working modes)");
  }

  void check_actuation() const {
    if (model_.na() != model_.dof())
      in_.fail(root_["joints"], "joints",
               fmt::format("{} actuated joint(s) for {} degree(s) of freedom; kinoatlas plans "
                           "for non-redundant actuation (as many actuators as freedoms)",
                           model_.na(), model_.dof()));
  }

  YAML::Node root_;
  YamlFields in_;
  Model model_;
  PointTable points_;
};

}  // namespace

Model parse_model(const std::string& yaml_text, const std::string& name) {
  return ModelReader(detail::parse_yaml_text(yaml_text, name), name).read();
}

Model load_model(const std::string& path) {
  return ModelReader(detail::parse_yaml_file(path), path).read();
}

}  // namespace kinoatlas
