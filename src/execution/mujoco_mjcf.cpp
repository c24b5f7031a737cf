// The mechanism as MJCF: see mujoco_mjcf.hpp.
#include <kinoatlas/core/error.hpp>

#include "mujoco_mjcf.hpp"
#include "mujoco_robot.hpp"

#include <fmt/format.h>

#include <numeric>
#include <utility>

namespace kinoatlas::detail {

namespace {

// MuJoCo's connect constraints are soft; these make them stiff: a time
// constant of two internal steps (MuJoCo's own stability bound) and an
// impedance close to 1.
constexpr const char* kSolref = "0.0005 1";
constexpr const char* kSolimp = "0.9999 0.9999 0.0001 0.5 2";
// A spatial cut hinge: its second connect this far along the axis, m.
constexpr double kHingeSpan = 0.1;
// MuJoCo needs positive masses and inertias: a massless link (a universal
// joint's cross) gets these, and every spatial inertia kInertiaFloor more.
constexpr double kMinMass = 1e-9;
constexpr double kInertiaFloor = 1e-10;

// One shape as a geom in its body's frame; no contype or conaffinity: only
// the explicit pairs of the <contact> section touch.
std::string geom_xml(const Shape& s, const std::string& name, const std::string& pad) {
  const Eigen::Quaterniond r(s.pose.linear());
  const Vec3 c = s.center();
  std::string size;
  switch (s.kind) {
    case ShapeKind::capsule:
      size = fmt::format("{:.17g} {:.17g}", s.radius, 0.5 * s.length);
      break;
    case ShapeKind::box:
      size = fmt::format("{:.17g} {:.17g} {:.17g}", 0.5 * s.size.x(), 0.5 * s.size.y(), 0.5 * s.size.z());
      break;
    case ShapeKind::sphere:
      size = fmt::format("{:.17g}", s.radius);
      break;
    case ShapeKind::cylinder:
      size = fmt::format("{:.17g} {:.17g}", s.radius, 0.5 * s.length);
      break;
  }
  return fmt::format(
      "{}<geom name=\"{}\" type=\"{}\" size=\"{}\" pos=\"{:.17g} {:.17g} {:.17g}\" "
      "quat=\"{:.17g} {:.17g} {:.17g} {:.17g}\" contype=\"0\" conaffinity=\"0\"/>\n",
      pad, name, to_string(s.kind), size, c.x(), c.y(), c.z(), r.w(), r.x(), r.y(), r.z());
}

std::string geoms_xml(const std::vector<Shape>& shapes, int entity, const std::string& pad) {
  std::string xml;
  for (std::size_t i = 0; i < shapes.size(); ++i) xml += geom_xml(shapes[i], geom_name(entity, i), pad);
  return xml;
}

// How the MJCF names and poses the mechanism: the engine's (names by
// index, so that no text from the model file reaches the XML; bodies at
// q = 0, the connects' second anchors set after compiling), or a file for
// users (the model's names, escaped; bodies at a configuration `pose`
// that closes the loops, with each joint's ref there, so that MuJoCo's
// qpos is q and each connect compiles closed).
struct XmlStyle {
  const Model* named = nullptr;
  VecX pose;
};

std::string escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string body_name(int link, const XmlStyle& style = {}) {
  if (link == 0) return "world";
  return style.named ? escaped(style.named->links[link].name) : fmt::format("link_{}", link);
}
std::string joint_name(int joint, const XmlStyle& style = {}) {
  return style.named ? escaped(style.named->joints[joint].name) : fmt::format("joint_{}", joint);
}

struct Inertial {
  double mass = 0.0;
  Vec3 com = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();  // about com, in the link's axes
};

// Everything fixed on `link`. A planar link turns about z alone: its
// inertia about z on the diagonal (MuJoCo needs all three positive).
// A file for users takes floors of 1e-12 (MuJoCo's eigenvalue test of an
// inertia passes them), so that its dynamics are the model's to about
// 1e-11; the engine's larger ones keep its stiff steps stable.
Inertial link_inertial(const Model& model, int link, bool file = false) {
  const double min_mass = file ? 1e-12 : kMinMass, floor = file ? 1e-12 : kInertiaFloor;
  Inertial in;
  for (const Body& b : model.bodies)
    if (b.link == link) {
      in.mass += b.mass;
      in.com += b.mass * b.com;
    }
  if (in.mass > 0) in.com /= in.mass;
  for (const Body& b : model.bodies)
    if (b.link == link) {
      const Vec3 d = b.com - in.com;
      in.inertia += b.inertia + b.mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
    }
  if (!model.spatial) in.inertia = std::max(in.inertia(2, 2), floor) * Mat3::Identity();
  if (in.mass <= 0) {
    in.mass = min_mass;
    in.inertia = floor * Mat3::Identity();
  }
  if (model.spatial) in.inertia += floor * Mat3::Identity();
  return in;
}

std::string vec_xml(const Vec3& v) { return fmt::format("{:.17g} {:.17g} {:.17g}", v.x(), v.y(), v.z()); }

// A child body's place in its parent at the style's pose: the joint's
// transform at q (walked backwards, the inverse one).
struct BodyPlace {
  Vec3 pos = Vec3::Zero();
  Eigen::Quaterniond turn = Eigen::Quaterniond::Identity();
};

BodyPlace body_place(const Joint& j, bool forward, double q) {
  const Vec3 from = forward ? j.parent_point : j.child_point, to = forward ? j.child_point : j.parent_point;
  const double s = forward ? q : -q;
  if (j.type == JointType::prismatic) return {from + s * j.axis - to, Eigen::Quaterniond::Identity()};
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(s, j.axis));
  return {from - (turn * to), turn};
}

std::string joint_xml(const Model& model, int index, bool forward, const XmlStyle& style) {
  const Joint& j = model.joints[index];
  // Walked backwards, the joint turns (slides) the other way.
  std::string xml =
      fmt::format("<joint name=\"{}\" type=\"{}\" pos=\"{}\" axis=\"{}\" damping=\"{:.17g}\"", joint_name(index, style),
                  j.type == JointType::revolute ? "hinge" : "slide", vec_xml(forward ? j.child_point : j.parent_point),
                  vec_xml((forward ? 1.0 : -1.0) * j.axis), j.damping);
  if (style.pose.size() > 0) xml += fmt::format(" ref=\"{:.17g}\"", style.pose[index]);
  if (style.named && j.lower && j.upper)  // walked backwards about -axis: the same value
    xml += fmt::format(" limited=\"true\" range=\"{:.17g} {:.17g}\"", *j.lower, *j.upper);
  return xml + "/>\n";
}

// The tree edge a body hangs from: a joint, or a spherical joint as a ball.
struct Edge {
  int joint = -1, ball = -1;
};

// A ball joint at the spherical joint's centre, in the body's frame, and
// where the body sits in its MuJoCo parent at q = 0.
std::string ball_xml(const SphericalJoint& s, int index, bool forward, BodyPlace& place) {
  Joint centre;  // the spherical joint's two points, as one joint's at q = 0
  centre.parent_point = s.parent_point;
  centre.child_point = s.child_point;
  place = body_place(centre, forward, 0.0);
  // Its damping is applied as torques, exactly as on the three angles (step).
  return fmt::format("<joint name=\"ball_{}\" type=\"ball\" pos=\"{}\" damping=\"0\"/>\n", index,
                     vec_xml(forward ? s.child_point : s.parent_point));
}

void write_body(const Model& model, const Tree& tree, int link, Edge from, std::string& xml, int depth,
                const XmlStyle& style) {
  const std::string pad(2 * depth, ' ');
  if (from.joint >= 0 || from.ball >= 0) {
    BodyPlace place;
    std::string joint;
    if (from.ball >= 0) {
      joint = ball_xml(tree.spherical[from.ball], from.ball, tree.spherical[from.ball].child == link, place);
    } else {
      const Joint& j = model.joints[from.joint];
      const bool forward = j.child == link;  // walked from parent to child
      // Our frames at q = 0: the child's origin is at parent_point - child_point
      // in the parent's frame, with the same orientation (docs/EXECUTION.md).
      place = body_place(j, forward, style.pose.size() > 0 ? style.pose[from.joint] : 0.0);
      joint = joint_xml(model, from.joint, forward, style);
    }
    const Inertial in = link_inertial(model, link, style.named != nullptr);
    const Mat3& I = in.inertia;
    xml += fmt::format("{}<body name=\"{}\" pos=\"{}\" quat=\"{:.17g} {:.17g} {:.17g} {:.17g}\">\n", pad,
                       body_name(link, style), vec_xml(place.pos), place.turn.w(), place.turn.x(), place.turn.y(),
                       place.turn.z());
    xml += pad + "  " + joint;
    xml += fmt::format(
        "{}  <inertial pos=\"{}\" mass=\"{:.17g}\" fullinertia=\"{:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\"/>\n",
        pad, vec_xml(in.com), in.mass, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
    xml += geoms_xml(model.links[link].shapes, link, pad + "  ");
    if (style.named && model.end_effector && model.end_effector->link == link)
      xml += fmt::format("{}  <site name=\"end_effector\" pos=\"{}\"/>\n", pad, vec_xml(model.end_effector->point));
  }
  for (int k = 0; k < model.nq(); ++k) {
    if (!tree.in_tree[k] || k == from.joint) continue;
    const Joint& j = model.joints[k];
    if (j.parent == link) write_body(model, tree, j.child, {k, -1}, xml, depth + 1, style);
    if (j.child == link) write_body(model, tree, j.parent, {k, -1}, xml, depth + 1, style);
  }
  for (int g = 0; g < static_cast<int>(tree.spherical.size()); ++g) {
    const SphericalJoint& b = tree.spherical[g];
    if (!tree.ball_in_tree[g] || g == from.ball) continue;
    if (b.parent == link) write_body(model, tree, b.child, {-1, g}, xml, depth + 1, style);
    if (b.child == link) write_body(model, tree, b.parent, {-1, g}, xml, depth + 1, style);
  }
  if (from.joint >= 0 || from.ball >= 0) xml += pad + "</body>\n";
}

// A file's motors (u is the joint's force: gear 1, ctrlrange the effort
// limit) and the settings MJCF has no place for, as kinoatlas: custom
// fields (docs/MJCF.md).
std::string motors_and_settings_xml(const Model& model, const Tree& tree) {
  const XmlStyle named{&model, VecX()};
  std::string xml = "  <actuator>\n";
  for (int j : model.actuated)
    xml += fmt::format(
        "    <motor name=\"{0}\" joint=\"{0}\" gear=\"1\" ctrllimited=\"true\" ctrlrange=\"{1:.17g} {2:.17g}\"/>\n",
        joint_name(j, named), -model.joints[j].effort_limit, model.joints[j].effort_limit);
  xml += "  </actuator>\n  <custom>\n";
  auto numeric = [&](const char* setting, int j, const std::string& data) {
    xml += fmt::format("    <numeric name=\"kinoatlas:{}:{}\" data=\"{}\"/>\n", setting, joint_name(j, named), data);
  };
  for (int j = 0; j < model.nq(); ++j)
    numeric("velocity_limit", j, fmt::format("{:.17g}", model.joints[j].velocity_limit));
  for (int j : tree.cut) {
    const Vec3& a = model.joints[j].axis;
    numeric("axis", j, fmt::format("{:.17g} {:.17g} {:.17g}", a.x(), a.y(), a.z()));
    numeric("damping", j, fmt::format("{:.17g}", model.joints[j].damping));
    if (model.joints[j].lower && model.joints[j].upper)
      numeric("range", j, fmt::format("{:.17g} {:.17g}", *model.joints[j].lower, *model.joints[j].upper));
  }
  std::vector<std::string> names, modes, reversed, loops;
  for (const Joint& j : model.joints) names.push_back(escaped(j.name));
  for (int j : model.working_mode) modes.push_back(escaped(model.joints[j].name));
  for (int j : tree.walked_backwards) reversed.push_back(escaped(model.joints[j].name));
  for (const Path& loop : model.loops) {
    std::vector<std::string> cycle;
    for (const PathStep& step : loop) cycle.push_back(escaped(model.joints[step.joint].name));
    loops.push_back(fmt::format("{}", fmt::join(cycle, " ")));
  }
  if (!loops.empty()) xml += fmt::format("    <text name=\"kinoatlas:loops\" data=\"{}\"/>\n", fmt::join(loops, "; "));
  if (!reversed.empty())
    xml += fmt::format("    <text name=\"kinoatlas:reversed\" data=\"{}\"/>\n", fmt::join(reversed, " "));
  xml += fmt::format("    <text name=\"kinoatlas:coordinates\" data=\"{}\"/>\n", fmt::join(names, " "));
  if (!modes.empty())
    xml += fmt::format("    <text name=\"kinoatlas:working_mode\" data=\"{}\"/>\n", fmt::join(modes, " "));
  return xml + "  </custom>\n";
}

std::string xml_of(const Model& model, const Tree& tree, const std::vector<Obstacle>& obstacles,
                   const std::vector<EntityPair>& pairs, const XmlStyle& style = {}) {
  std::string xml = fmt::format("<mujoco model=\"{}\">\n", style.named ? escaped(model.name) : "kinoatlas");
  xml += "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n";
  xml += fmt::format(
      "  <option timestep=\"{:g}\" integrator=\"RK4\" gravity=\"{}\">\n"
      "  </option>\n",
      kMaxTimestep, vec_xml(model.gravity));
  xml += "  <worldbody>\n";
  xml += geoms_xml(model.links[0].shapes, 0, "    ");
  const int links = static_cast<int>(model.links.size());
  for (std::size_t o = 0; o < obstacles.size(); ++o)
    xml += geoms_xml({obstacles[o].shape}, links + static_cast<int>(o), "    ");
  write_body(model, tree, 0, {}, xml, 1, style);
  xml += "  </worldbody>\n  <contact>\n";
  for (const EntityPair& p : pairs) {
    const std::size_t na = entity_shapes(model, obstacles, p.a).size(),
                      nb = entity_shapes(model, obstacles, p.b).size();
    for (std::size_t i = 0; i < na; ++i)
      for (std::size_t k = 0; k < nb; ++k)
        xml += fmt::format("    <pair geom1=\"{}\" geom2=\"{}\"/>\n", geom_name(p.a, i), geom_name(p.b, k));
  }
  xml += "  </contact>\n  <equality>\n";
  for (const Connect& c : connects(model, tree))
    xml += fmt::format(
        "    <connect{} body1=\"{}\" body2=\"{}\" anchor=\"{}\" "
        "solref=\"{}\" solimp=\"{}\"/>\n",
        style.named ? fmt::format(" name=\"{}{}\"", joint_name(c.joint, style), c.second ? ":axis" : "") : "",
        body_name(c.parent, style), body_name(c.child, style), vec_xml(c.parent_anchor), kSolref, kSolimp);
  xml += "  </equality>\n";
  if (style.named) xml += motors_and_settings_xml(model, tree);
  return xml + "</mujoco>\n";
}

// From the base out, as write_body walks the tree: which joints and balls
// it crosses from child to parent.
void record_walk(const Model& model, Tree& tree) {
  std::vector<int> reached{0};
  std::vector<bool> crossed(model.nq(), false), ball_crossed(tree.spherical.size(), false);
  tree.ball_walked_backwards.assign(tree.spherical.size(), false);
  for (std::size_t i = 0; i < reached.size(); ++i) {
    const int link = reached[i];
    for (int k = 0; k < model.nq(); ++k) {
      const Joint& j = model.joints[k];
      if (!tree.in_tree[k] || crossed[k] || (j.parent != link && j.child != link)) continue;
      crossed[k] = true;
      if (j.child == link) tree.walked_backwards.push_back(k);
      reached.push_back(j.child == link ? j.parent : j.child);
    }
    for (std::size_t g = 0; g < tree.spherical.size(); ++g) {
      const SphericalJoint& b = tree.spherical[g];
      if (!tree.ball_in_tree[g] || ball_crossed[g] || (b.parent != link && b.child != link)) continue;
      ball_crossed[g] = true;
      tree.ball_walked_backwards[g] = b.child == link;
      reached.push_back(b.child == link ? b.parent : b.child);
    }
  }
}

}  // namespace

Tree spanning_tree(const Model& model, bool balls) {
  std::vector<int> root(model.links.size());
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](int l) {
    while (root[l] != l) l = root[l] = root[root[l]];
    return l;
  };
  std::vector<int> order = model.actuated;
  for (int u : model.unactuated) order.push_back(u);
  Tree tree;
  tree.in_tree.assign(model.nq(), false);
  if (balls) tree.spherical = spherical_joints(model);
  std::vector<int> ball_of(model.nq(), -1);
  for (std::size_t g = 0; g < tree.spherical.size(); ++g)
    for (int j : tree.spherical[g].joints) ball_of[j] = static_cast<int>(g);
  tree.ball_in_tree.assign(tree.spherical.size(), false);
  std::vector<char> joined(tree.spherical.size(), 0);
  for (int j : order) {
    const int g = ball_of[j];
    if (g >= 0 && std::exchange(joined[g], 1)) continue;  // one edge per ball
    const int parent = g >= 0 ? tree.spherical[g].parent : model.joints[j].parent;
    const int child = g >= 0 ? tree.spherical[g].child : model.joints[j].child;
    const int a = find(parent), b = find(child);
    if (a != b) root[a] = b;
    if (g >= 0)
      tree.ball_in_tree[g] = a != b;
    else if (a == b)
      tree.cut.push_back(j);
    else
      tree.in_tree[j] = true;
  }
  record_walk(model, tree);
  for (int j : tree.cut) {
    const Joint& joint = model.joints[j];
    if (joint.actuated || joint.type != JointType::revolute)
      throw InputError(model.source, 0, "joints",
                       fmt::format("the MuJoCo engine closes loops at passive revolute joints; "
                                   "joint '{}' would have to be cut",
                                   joint.name));
  }
  return tree;
}

std::string geom_name(int entity, std::size_t shape) { return fmt::format("geom_{}_{}", entity, shape); }

std::vector<Connect> connects(const Model& model, const Tree& tree) {
  std::vector<Connect> out;
  for (std::size_t g = 0; g < tree.spherical.size(); ++g) {
    const SphericalJoint& b = tree.spherical[g];
    if (!tree.ball_in_tree[g]) out.push_back({b.joints[2], false, b.parent, b.child, b.parent_point, b.child_point});
  }
  for (int j : tree.cut) {
    const Joint& joint = model.joints[j];
    out.push_back({j, false, joint.parent, joint.child, joint.parent_point, joint.child_point});
    if (model.spatial) {
      const Vec3 along = kHingeSpan * joint.axis;  // the same in both frames
      out.push_back({j, true, joint.parent, joint.child, joint.parent_point + along, joint.child_point + along});
    }
  }
  return out;
}

std::string engine_xml(const Model& model, const Tree& tree, const std::vector<Obstacle>& obstacles,
                       const std::vector<EntityPair>& pairs) {
  return xml_of(model, tree, obstacles, pairs);
}
std::string engine_body_name(int link) { return body_name(link); }
std::string engine_joint_name(int joint) { return joint_name(joint); }

std::string mujoco_model_xml(const Model& model, const VecX& pose) {
  for (const Link& l : model.links)
    if (&l != &model.links.front() && l.name == "world")
      throw InputError(model.source, 0, "links", "a link named 'world' would be MuJoCo's world body");
  for (const Joint& j : model.joints)
    if (j.name.find_first_of(" \t") != std::string::npos)
      throw InputError(model.source, 0, "joints",
                       fmt::format("'{}': MJCF's lists of names are split at spaces", j.name));
  XmlStyle style{&model, pose};
  return xml_of(model, spanning_tree(model, false), {}, {}, style);
}

std::string mujoco_xml(const Model& model, const std::vector<Obstacle>& obstacles,
                       const CollisionSettings& collisions) {
  return xml_of(model, spanning_tree(model, true), obstacles, checked_pairs(model, obstacles, collisions));
}

}  // namespace kinoatlas::detail
