#include <kinoatlas/model/mjcf_import.hpp>
#include <kinoatlas/model/model_io.hpp>

#include "core/input_text.hpp"
#include "core/yaml_fields.hpp"
#include "model/shape_io.hpp"

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <array>
#include <filesystem>
#include <deque>
#include <map>
#include <numeric>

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

void require_planar(const Model& model, const std::string& stage) {
  if (!model.spatial) return;
  throw InputError(model.source, 0, "space",
                   fmt::format("{} handles planar models only, and model '{}' is spatial", stage, model.name));
}

namespace {

using detail::index_field;
using detail::sub_field;
using detail::YamlFields;

// Named geometry points of every link, for fields that accept a name.
using PointTable = std::vector<std::map<std::string, Vec3>>;

// A universal (spherical) joint of the file: its name and the two (three)
// revolute joints it became (docs/MODEL_FORMAT.md, "Spatial models").
struct CompositeJoint {
  std::string name;
  std::vector<int> joints;  // joint indices: parent -> cross, ..., cross -> child
};

// Two unit axes count as orthogonal when their dot product is below this.
constexpr double kOrthogonalityTolerance = 1e-6;

class ModelReader {
 public:
  ModelReader(const YAML::Node& root, const std::string& file) : root_(root), in_(file) {}

  Model read() {
    in_.allow_only(root_,
                   {"name", "space", "gravity", "base", "links", "joints", "loops", "loads", "end_effector",
                    "working_mode", "singularity_factor"},
                   "");
    model_.name = in_.text(in_.require(root_, "name", ""), "name");
    model_.source = in_.file();
    read_space();
    if (root_["gravity"]) model_.gravity = vector3(root_["gravity"], "gravity");
    read_base();
    read_links();
    read_joints();
    read_loads();
    build_tree();
    read_loops();
    read_end_effector();
    read_working_mode();
    read_singularity_factor();
    check_actuation();
    return model_;
  }

 private:
  void read_space() {
    const YAML::Node node = root_["space"];
    if (!node) return;
    const std::string space = in_.text(node, "space");
    if (space == "spatial") {
      model_.spatial = true;
      model_.gravity = Vec3(0.0, 0.0, -9.80665);
    } else if (space != "planar") {
      in_.fail(node, "space", fmt::format("expected planar or spatial, not '{}'", space));
    }
  }

  // A point or vector of the model's space: [x, y] in a planar model (z = 0),
  // [x, y, z] in a spatial one.
  Vec3 vector3(const YAML::Node& node, const std::string& field) const {
    if (model_.spatial) return in_.vector(node, field, 3);
    const Vec2 p = in_.vec2(node, field);
    return Vec3(p.x(), p.y(), 0.0);
  }

  // A planar inertia is the scalar about z; a spatial one is 3 numbers (the
  // diagonal in link axes) or a symmetric positive semi-definite 3 x 3.
  Mat3 inertia(const YAML::Node& node, const std::string& field) const {
    Mat3 inertia = Mat3::Zero();
    if (!model_.spatial) {
      inertia(2, 2) = in_.non_negative(node, field);
      return inertia;
    }
    if (node.IsSequence() && node.size() == 3 && node[0].IsScalar()) {
      for (int i = 0; i < 3; ++i)
        inertia(i, i) = in_.non_negative(node[i], index_field(field, static_cast<std::size_t>(i)));
      return inertia;
    }
    if (!node.IsSequence() || node.size() != 3)
      in_.fail(node, field, "expected [ixx, iyy, izz] or a 3 x 3 matrix (three rows of three)");
    for (int i = 0; i < 3; ++i)
      inertia.row(i) = in_.vector(node[i], index_field(field, static_cast<std::size_t>(i)), 3);
    if ((inertia - inertia.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + inertia.norm()))
      in_.fail(node, field, "an inertia matrix must be symmetric");
    const double least = Eigen::SelfAdjointEigenSolver<Mat3>(inertia).eigenvalues()[0];
    if (least < -1e-9 * (1.0 + inertia.norm()))
      in_.fail(node, field, fmt::format("an inertia matrix must be positive semi-definite (eigenvalue {:.3g})", least));
    return inertia;
  }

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
      points_[link][name] = vector3(entry.second, sub_field(field, "points." + name));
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
        in_.fail(node["name"], sub_field(field, "name"), fmt::format("duplicate link name '{}'", link.name));
      link.mass = in_.non_negative(in_.require(node, "mass", field), sub_field(field, "mass"));
      link.inertia = inertia(in_.require(node, "inertia", field), sub_field(field, "inertia"));
      model_.links.push_back(link);
      points_.emplace_back();
      read_points(node, static_cast<int>(model_.links.size()) - 1, field);
      model_.links.back().com =
          point(in_.require(node, "com", field), static_cast<int>(model_.links.size()) - 1, sub_field(field, "com"));
      read_shapes(node, static_cast<int>(model_.links.size()) - 1, field);
      const Link& l = model_.links.back();
      model_.bodies.push_back({l.name, static_cast<int>(model_.links.size()) - 1, l.mass, l.com, l.inertia});
    }
  }

  // A point given as coordinates or as the name of one of the link's points.
  Vec3 point(const YAML::Node& node, int link, const std::string& field) const {
    if (node.IsScalar()) {
      const auto found = points_[link].find(node.Scalar());
      if (found == points_[link].end())
        in_.fail(node, field, fmt::format("link '{}' has no point named '{}'", model_.links[link].name, node.Scalar()));
      return found->second;
    }
    return vector3(node, field);
  }

  // The link's collision geometry (docs/COLLISIONS.md), points in its frame.
  void read_shapes(const YAML::Node& link_node, int link, const std::string& field) {
    const YAML::Node shapes = link_node["shapes"];
    if (!shapes) return;
    const std::string list = sub_field(field, "shapes");
    in_.require_sequence(shapes, list);
    if (shapes.size() > static_cast<std::size_t>(kMaxLinkShapes))
      in_.fail(shapes, list, fmt::format("{} shapes, more than the {} a link may have", shapes.size(), kMaxLinkShapes));
    const detail::PointReader at = [&](const YAML::Node& node, const std::string& f) {
      if (node.IsScalar()) return point(node, link, f);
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

  // A direction: [x, y, z] (normalised) or a name, x, +x, -x, ..., -z.
  Vec3 direction(const YAML::Node& node, const std::string& field) const {
    if (node.IsScalar()) {
      const std::string name = in_.text(node, field);
      const std::string bare = (name.size() == 2 && (name[0] == '+' || name[0] == '-')) ? name.substr(1) : name;
      const double sign = name[0] == '-' ? -1.0 : 1.0;
      if (bare == "x") return sign * Vec3::UnitX();
      if (bare == "y") return sign * Vec3::UnitY();
      if (bare == "z") return sign * Vec3::UnitZ();
      in_.fail(node, field, fmt::format("expected [x, y, z] or one of x, -x, y, -y, z, -z, not '{}'", name));
    }
    const Vec3 axis = in_.vector(node, field, 3);
    if (axis.norm() < 1e-9) in_.fail(node, field, "an axis must not be the zero vector");
    return axis.normalized();
  }

  // A revolute axis: +z or -z in a planar model, any direction in space.
  Vec3 revolute_axis(const YAML::Node& node, const std::string& field) const {
    if (!node) return Vec3::UnitZ();
    if (model_.spatial) return direction(node, field);
    const std::string axis = in_.text(node, field);
    if (axis == "+z" || axis == "z") return Vec3::UnitZ();
    if (axis == "-z") return -Vec3::UnitZ();
    in_.fail(node, field, fmt::format("a planar joint's axis is +z or -z, not '{}'", axis));
  }

  // The joint's kind and its axis (revolute) or slide direction (prismatic).
  void read_joint_type(const YAML::Node& node, const std::string& field, const std::string& type, Joint& joint) {
    if (type == "revolute") {
      joint.type = JointType::revolute;
      if (node["direction"])
        in_.fail(node["direction"], sub_field(field, "direction"), "a revolute joint has an axis, not a direction");
      joint.axis = revolute_axis(node["axis"], sub_field(field, "axis"));
    } else if (type == "prismatic") {
      joint.type = JointType::prismatic;
      const YAML::Node dir = in_.require(node, "direction", field);
      const Vec3 d = vector3(dir, sub_field(field, "direction"));
      if (d.norm() < 1e-12) in_.fail(dir, sub_field(field, "direction"), "must not be the zero vector");
      joint.axis = d.normalized();
    } else {
      in_.fail(node["type"], sub_field(field, "type"),
               fmt::format("unknown joint type '{}' (revolute, prismatic{})", type,
                           model_.spatial ? ", universal or spherical" : ""));
    }
  }

  // Fields every coordinate of a joint has: damping, limits, actuation.
  void read_coordinate(const YAML::Node& node, const std::string& field, Joint& joint) {
    if (node["damping"]) joint.damping = in_.non_negative(node["damping"], sub_field(field, "damping"));
    joint.velocity_limit = in_.positive(in_.require(node, "velocity_limit", field), sub_field(field, "velocity_limit"));
    if (const YAML::Node limits = node["position_limits"]) {
      const Vec2 range = in_.vec2(limits, sub_field(field, "position_limits"));
      if (range[0] >= range[1])
        in_.fail(limits, sub_field(field, "position_limits"), "lower limit must be below the upper one");
      joint.lower = range[0];
      joint.upper = range[1];
    }
    if (node["actuated"]) joint.actuated = in_.boolean(node["actuated"], sub_field(field, "actuated"));
    if (joint.actuated) {
      joint.effort_limit = in_.positive(in_.require(node, "effort_limit", field), sub_field(field, "effort_limit"));
    } else if (node["effort_limit"]) {
      in_.fail(node["effort_limit"], sub_field(field, "effort_limit"),
               "only an actuated joint has an effort limit (add 'actuated: true')");
    }
  }

  void require_new_joint_name(const YAML::Node& node, const std::string& field, const std::string& name) const {
    bool taken = model_.joint_index(name) >= 0;
    for (const CompositeJoint& u : composites_) taken = taken || u.name == name;
    if (taken) in_.fail(node, field, fmt::format("duplicate joint name '{}'", name));
  }

  void add_joint(const Joint& joint) {
    model_.joints.push_back(joint);
    const int index = static_cast<int>(model_.joints.size()) - 1;
    (joint.actuated ? model_.actuated : model_.unactuated).push_back(index);
  }

  // Two (universal) or three (spherical) revolute joints through one point
  // with massless cross links between them; every axis is given, like the
  // first, in the parent's frame at q = 0 (where every frame has the
  // base's orientation), and they are mutually orthogonal.
  void add_composite_joint(const YAML::Node& node, const std::string& field, Joint joint, const std::string& kind) {
    const std::size_t n = kind == "universal" ? 2 : 3;
    if (!model_.spatial)
      in_.fail(node["type"], sub_field(field, "type"),
               fmt::format("a {} joint needs a spatial model (space: spatial)", kind));
    if (joint.actuated)
      in_.fail(node["actuated"], sub_field(field, "actuated"),
               fmt::format("a {} joint cannot be actuated (model its motor as a revolute joint)", kind));
    const std::vector<Vec3> axes = composite_axes(node, field, kind, n);
    const std::vector<std::string> names = composite_coordinates(node, field, joint.name, n);
    CompositeJoint composite{joint.name, {}};
    for (std::size_t i = 0; i < n; ++i) {
      Joint part = joint;
      part.type = JointType::revolute;
      part.name = names[i];
      part.axis = axes[i];
      if (i > 0) {
        part.parent = static_cast<int>(model_.links.size()) - 1;
        part.parent_point = Vec3::Zero();
      }
      if (i + 1 < n) {
        Link cross;
        cross.name = joint.name + (i == 0 ? "_cross" : fmt::format("_cross{}", i + 1));
        if (model_.link_index(cross.name) >= 0)
          in_.fail(node["name"], sub_field(field, "name"),
                   fmt::format("link name '{}' (the {} joint's cross) is taken", cross.name, kind));
        model_.links.push_back(cross);
        points_.emplace_back();
        part.child = static_cast<int>(model_.links.size()) - 1;
        part.child_point = Vec3::Zero();
      }
      add_joint(part);
      composite.joints.push_back(model_.nq() - 1);
    }
    composites_.push_back(composite);
  }

  std::vector<Vec3> composite_axes(const YAML::Node& node, const std::string& field, const std::string& kind,
                                   std::size_t n) const {
    const YAML::Node axes = in_.require(node, "axes", field);
    const std::string axes_field = sub_field(field, "axes");
    if (!axes.IsSequence() || axes.size() != n)
      in_.fail(axes, axes_field,
               n == 2 ? "expected two axes [first, second]" : "expected three axes [first, second, third]");
    std::vector<Vec3> out;
    for (std::size_t i = 0; i < n; ++i) out.push_back(direction(axes[i], index_field(axes_field, i)));
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = i + 1; k < n; ++k)
        if (std::abs(out[i].dot(out[k])) > kOrthogonalityTolerance)
          in_.fail(axes, axes_field,
                   fmt::format("the axes of a {} joint must be orthogonal (the unit vectors' dot product of axes {} "
                               "and {} is {:.6g})",
                               kind, i, k, out[i].dot(out[k])));
    return out;
  }

  std::vector<std::string> composite_coordinates(const YAML::Node& node, const std::string& field,
                                                 const std::string& name, std::size_t n) const {
    std::vector<std::string> names;
    for (std::size_t i = 0; i < n; ++i) names.push_back(fmt::format("{}_{}", name, i + 1));
    if (const YAML::Node given = node["coordinates"]) {
      const std::string f = sub_field(field, "coordinates");
      if (!given.IsSequence() || given.size() != n) in_.fail(given, f, fmt::format("expected {} names", n));
      for (std::size_t i = 0; i < n; ++i) names[i] = in_.text(given[i], index_field(f, i));
    }
    for (std::size_t i = 0; i < n; ++i) {
      require_new_joint_name(node, sub_field(field, "coordinates"), names[i]);
      for (std::size_t k = 0; k < i; ++k)
        if (names[k] == names[i])
          in_.fail(node["coordinates"], sub_field(field, "coordinates"),
                   fmt::format("duplicate joint name '{}'", names[i]));
    }
    return names;
  }

  void read_joints() {
    const YAML::Node joints = in_.require(root_, "joints", "");
    in_.require_sequence(joints, "joints");
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const YAML::Node node = joints[i];
      const std::string field = index_field("joints", i);
      in_.require_map(node, field);
      const std::string type = in_.text(in_.require(node, "type", field), sub_field(field, "type"));
      const bool universal = type == "universal" || type == "spherical";
      std::vector<std::string> keys{"name",        "type",    "parent",         "parent_point",    "child",
                                    "child_point", "damping", "velocity_limit", "position_limits", "actuated",
                                    "effort_limit"};
      keys.emplace_back(universal ? "axes" : "axis");
      keys.emplace_back(universal ? "coordinates" : "direction");
      in_.allow_only(node, keys, field);
      Joint joint;
      joint.name = in_.text(in_.require(node, "name", field), sub_field(field, "name"));
      require_new_joint_name(node["name"], sub_field(field, "name"), joint.name);
      if (!universal) read_joint_type(node, field, type, joint);
      joint.parent = link_ref(in_.require(node, "parent", field), sub_field(field, "parent"));
      joint.child = link_ref(in_.require(node, "child", field), sub_field(field, "child"));
      if (joint.parent == joint.child)
        in_.fail(node["child"], sub_field(field, "child"), "a joint must connect two different links");
      joint.parent_point =
          point(in_.require(node, "parent_point", field), joint.parent, sub_field(field, "parent_point"));
      joint.child_point = point(in_.require(node, "child_point", field), joint.child, sub_field(field, "child_point"));
      read_coordinate(node, field, joint);
      if (universal) {
        add_composite_joint(node, field, joint, type);
      } else {
        add_joint(joint);
      }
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
      body.name = node["name"] ? in_.text(node["name"], sub_field(field, "name")) : fmt::format("load{}", i);
      body.link = link_ref(in_.require(node, "link", field), sub_field(field, "link"));
      if (body.link == 0) in_.fail(node["link"], sub_field(field, "link"), "a load on the fixed base has no effect");
      body.mass = in_.non_negative(in_.require(node, "mass", field), sub_field(field, "mass"));
      body.com = point(in_.require(node, "com", field), body.link, sub_field(field, "com"));
      if (node["inertia"]) body.inertia = inertia(node["inertia"], sub_field(field, "inertia"));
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
                 fmt::format("link '{}' is not connected to the base by joints", model_.links[l].name));
  }

  void read_loops() {
    const int cycles = static_cast<int>(model_.joints.size()) - (static_cast<int>(model_.links.size()) - 1);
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
               fmt::format("{} loop(s) listed, but the joints form {} independent loop(s)", loops.size(), cycles));
    for (std::size_t l = 0; l < loops.size(); ++l) model_.loops.push_back(read_loop(loops[l], index_field("loops", l)));
  }

  // A joint as a loop lists it: one joint, or the two a universal joint
  // became, with the links at its two ends.
  struct LoopJoint {
    std::vector<int> joints;
    int parent = 0, child = 0;
  };

  LoopJoint loop_joint(const YAML::Node& node, const std::string& field) const {
    const std::string name = in_.text(node, field);
    for (const CompositeJoint& u : composites_)
      if (u.name == name)
        return {u.joints, model_.joints[u.joints.front()].parent, model_.joints[u.joints.back()].child};
    const int j = model_.joint_index(name);
    if (j < 0) in_.fail(node, field, fmt::format("unknown joint '{}'", name));
    return {{j}, model_.joints[j].parent, model_.joints[j].child};
  }

  Path read_loop(const YAML::Node& node, const std::string& field) const {
    in_.require_sequence(node, field);
    if (node.size() < 2) in_.fail(node, field, "a loop needs at least two joints");
    std::vector<LoopJoint> joints;
    for (std::size_t i = 0; i < node.size(); ++i) {
      joints.push_back(loop_joint(node[i], index_field(field, i)));
      for (std::size_t seen = 0; seen < i; ++seen)
        if (joints[seen].joints == joints[i].joints)
          in_.fail(node[i], index_field(field, i),
                   fmt::format("joint '{}' appears twice in the loop", node[i].Scalar()));
    }
    // Start on the end of the first joint that the second joint does not share.
    const LoopJoint& first = joints[0];
    const LoopJoint& second = joints[1];
    const bool child_shared = first.child == second.parent || first.child == second.child;
    const int start = child_shared ? first.parent : first.child;
    Path path;
    int at = start;
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const LoopJoint& joint = joints[i];
      if (joint.parent == at) {
        for (int j : joint.joints) path.push_back({j, 1});
        at = joint.child;
      } else if (joint.child == at) {
        for (auto j = joint.joints.rbegin(); j != joint.joints.rend(); ++j) path.push_back({*j, -1});
        at = joint.parent;
      } else {
        in_.fail(node[i], index_field(field, i),
                 fmt::format("joint '{}' does not touch link '{}', where the loop has arrived", node[i].Scalar(),
                             model_.links[at].name));
      }
    }
    if (at != start)
      in_.fail(node, field,
               fmt::format("the loop ends at link '{}' instead of returning to '{}'", model_.links[at].name,
                           model_.links[start].name));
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
    if (model_.working_mode.size() > 8) in_.fail(node, "working_mode", "at most 8 coordinates (256 working modes)");
  }

  // det(Phi_r) = constant prod q_j^p prod cos(q_k) s (model.hpp): powers of
  // prismatic coordinates whose lower limit is positive, cosines of
  // revolute ones.
  void read_singularity_factor() {
    const YAML::Node node = root_["singularity_factor"];
    if (!node) return;
    const std::string field = "singularity_factor";
    in_.require_map(node, field);
    in_.allow_only(node, {"constant", "powers", "cosines"}, field);
    SingularityFactor& f = model_.singularity_factor;
    if (const YAML::Node c = node["constant"]) {
      f.constant = in_.number(c, field + ".constant");
      if (f.constant == 0.0) in_.fail(c, field + ".constant", "must not be 0");
    }
    if (const YAML::Node powers = node["powers"]) {
      in_.require_map(powers, field + ".powers");
      for (const auto& entry : powers) {
        const std::string name = entry.first.as<std::string>(), sub = field + ".powers." + name;
        const int j = factor_coordinate(entry.first, sub, name);
        const Joint& joint = model_.joints[j];
        if (joint.type != JointType::prismatic || !joint.lower || *joint.lower <= 0.0)
          in_.fail(entry.first, sub, "a power needs a prismatic joint whose lower position limit is positive");
        const double p = in_.number(entry.second, sub);
        if (!(std::abs(p) <= 12.0)) in_.fail(entry.second, sub, "must be in [-12, 12]");
        f.powers.emplace_back(j, p);
      }
    }
    if (const YAML::Node cosines = node["cosines"]) {
      in_.require_sequence(cosines, field + ".cosines");
      for (std::size_t i = 0; i < cosines.size(); ++i) {
        const std::string sub = index_field(field + ".cosines", i);
        const int j = factor_coordinate(cosines[i], sub, in_.text(cosines[i], sub));
        if (model_.joints[j].type != JointType::revolute) in_.fail(cosines[i], sub, "a cosine needs a revolute joint");
        f.cosines.push_back(j);
      }
    }
  }

  int factor_coordinate(const YAML::Node& node, const std::string& field, const std::string& name) const {
    const int j = model_.joint_index(name);
    if (j < 0) in_.fail(node, field, fmt::format("unknown joint '{}'", name));
    return j;
  }

  void check_actuation() {
    if (model_.spatial) {
      // Every row until a closed state says which are independent
      // (select_closure_rows); the count of freedoms is known only then.
      model_.closure_rows.resize(6 * model_.loops.size());
      std::iota(model_.closure_rows.begin(), model_.closure_rows.end(), 0);
      if (model_.na() < model_.dof())
        in_.fail(root_["joints"], "joints",
                 fmt::format("{} actuated joint(s) for at least {} degree(s) of freedom", model_.na(), model_.dof()));
      return;
    }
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
  std::vector<CompositeJoint> composites_;
};

}  // namespace

Model parse_model(const std::string& yaml_text, const std::string& name) {
  return ModelReader(detail::parse_yaml_text(yaml_text, name), name).read();
}

bool is_mjcf_path(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext == ".xml" || ext == ".mjcf";
}

std::string model_file_text(const std::string& path) {
  if (!is_mjcf_path(path)) return detail::read_input_file(path);
  detail::read_input_file(path);  // the same checks as a YAML file gets; MuJoCo then reads it
  return mjcf_model_yaml(path);
}

Model load_model(const std::string& path) {
  if (is_mjcf_path(path)) {
    Model model;
    try {
      model = parse_model(model_file_text(path), path);
    } catch (const InputError& e) {
      if (e.file() != path || e.line() == 0) throw;
      throw InputError(path, 0, e.field(), e.problem());  // the line was the imported text's, not the file's
    }
    model.source = path;
    return model;
  }
  return ModelReader(detail::parse_yaml_file(path), path).read();
}

}  // namespace kinoatlas
