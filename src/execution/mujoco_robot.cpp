// The mechanism in MuJoCo: a spanning tree of hinge (slide) joints, every
// other joint cut: an `equality connect` in the plane, two along its axis in
// space (a hinge); masses and inertias from the model.
#include <kinoatlas/collision/work_cell.hpp>
#include <kinoatlas/model/constraint_projection.hpp>
#include <kinoatlas/core/angle.hpp>
#include <kinoatlas/core/error.hpp>

#include "mujoco_robot.hpp"
#include "spherical_joint.hpp"

#include <mujoco/mujoco.h>

#include <unistd.h>

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <cstring>
#include <map>
#include <mutex>
#include <numeric>
#include <utility>

namespace kinoatlas::detail {

namespace {

// MuJoCo's connect constraints are soft; these make them stiff: a time
// constant of two internal steps (MuJoCo's own stability bound) and an
// impedance close to 1. Each step() runs internal steps of at most
// kMaxTimestep.
constexpr double kMaxTimestep = 2.5e-4;
constexpr const char* kSolref = "0.0005 1";
constexpr const char* kSolimp = "0.9999 0.9999 0.0001 0.5 2";
// A spatial cut hinge: its second connect this far along the axis, m.
constexpr double kHingeSpan = 0.1;
// MuJoCo needs positive masses and inertias: a massless link (a universal
// joint's cross) gets these, and every spatial inertia kInertiaFloor more.
constexpr double kMinMass = 1e-9;
constexpr double kInertiaFloor = 1e-10;

// The joints of a spanning tree (actuated first, so that every actuator is
// a MuJoCo joint) and the cut joints that close the loops. The engine's
// tree writes each spherical joint as one ball (without its cross links);
// a cut one is one connect, a point held together.
struct Tree {
  std::vector<bool> in_tree;  // MuJoCo hinges and slides
  std::vector<int> cut;
  std::vector<int> walked_backwards;  // tree joints whose child is the body nearer the base
  std::vector<SphericalJoint> spherical;
  std::vector<bool> ball_in_tree;  // of each spherical joint; else it is cut
};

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
  // From the base out, as write_body walks it: which joints it crosses from child to parent.
  std::vector<int> reached{0};
  std::vector<bool> crossed(model.nq(), false);
  for (std::size_t i = 0; i < reached.size(); ++i)
    for (int k = 0; k < model.nq(); ++k) {
      const Joint& j = model.joints[k];
      if (!tree.in_tree[k] || crossed[k] || (j.parent != reached[i] && j.child != reached[i])) continue;
      crossed[k] = true;
      if (j.child == reached[i]) tree.walked_backwards.push_back(k);
      reached.push_back(j.child == reached[i] ? j.parent : j.child);
    }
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

// The shapes of a scene entity (a link's, or an obstacle's one).
std::string geom_name(int entity, std::size_t shape) { return fmt::format("geom_{}_{}", entity, shape); }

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

// The equality connects that close the cut joints: a connect holds one
// point of the two links together; in the plane that is a hinge, in space
// a second one along the axis makes it one.
struct Connect {
  int joint;            // the cut joint
  bool second = false;  // a spatial hinge's connect along its axis
  int parent, child;
  Vec3 parent_anchor, child_anchor;  // in each link's frame
};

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
  if (!style.named) xml += "  <size nuserdata=\"1\"/>\n";  // the robot, for the damping (MujocoRobot)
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

class MujocoRobot final : public SimulatedRobot {
 public:
  MujocoRobot(const Model& model, Tree tree, const std::vector<Obstacle>& obstacles,
              const CollisionSettings& collisions)
      : model_(model), tree_(std::move(tree)), obstacles_(obstacles), closure_(model) {
    const std::string xml = xml_of(model_, tree_, obstacles_, checked_pairs(model_, obstacles_, collisions));
    // MuJoCo 2.2 loads models from files: write the MJCF to a temporary one.
    const std::string path = (std::filesystem::temp_directory_path() /
                              fmt::format("kinoatlas_{}_{}.xml", getpid(), static_cast<const void*>(this)))
                                 .string();
    { std::ofstream(path) << xml; }
    char error[1000] = "";
    m_ = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
    std::filesystem::remove(path);
    if (!m_) throw NumericalError(std::string("MuJoCo could not load the model: ") + error);
    d_ = mj_makeData(m_);
    static std::once_flag installed;
    std::call_once(installed, [] { mjcb_passive = &MujocoRobot::add_damping; });
    store_in_user_slot();
    for (int j : tree_.cut) damped_ = damped_ || model_.joints[j].damping > 0;
    for (const SphericalJoint& b : tree_.spherical) damped_ = damped_ || b.damping > 0;
    // The compiler placed each connect's second anchor where body2 is at
    // qpos = 0, where our loops are open: put it at the joint's point.
    const std::vector<Connect> cs = connects(model_, tree_);
    for (std::size_t e = 0; e < cs.size(); ++e)
      for (int k = 0; k < 3; ++k) m_->eq_data[e * mjNEQDATA + 3 + k] = cs[e].child_anchor[k];
    for (int j = 0; j < model_.nq(); ++j) {
      qpos_[j] = tree_.in_tree[j] ? m_->jnt_qposadr[mj_name2id(m_, mjOBJ_JOINT, joint_name(j).c_str())] : -1;
      dof_[j] = tree_.in_tree[j] ? m_->jnt_dofadr[mj_name2id(m_, mjOBJ_JOINT, joint_name(j).c_str())] : -1;
    }
    for (std::size_t g = 0; g < tree_.spherical.size(); ++g) {
      if (!tree_.ball_in_tree[g]) continue;
      const int id = mj_name2id(m_, mjOBJ_JOINT, fmt::format("ball_{}", g).c_str());
      ball_qpos_[g] = m_->jnt_qposadr[id];
      ball_dof_[g] = m_->jnt_dofadr[id];
    }
    for (std::size_t l = 0; l < model_.links.size(); ++l)
      body_.push_back(mj_name2id(m_, mjOBJ_BODY, body_name(static_cast<int>(l)).c_str()));
    for (int body : body_) {
      int depth = body < 0 ? -1 : 0;
      for (int k = body; k > 0; k = m_->body_parentid[k]) ++depth;
      link_depth_.push_back(depth);
    }
    q_ = VecX::Zero(model_.nq());
    v_ = VecX::Zero(model_.nq());
    const int entities = static_cast<int>(model_.links.size() + obstacles_.size());
    for (int e = 0; e < entities; ++e)
      for (std::size_t i = 0; i < entity_shapes(model_, obstacles_, e).size(); ++i)
        geom_entity_[mj_name2id(m_, mjOBJ_GEOM, geom_name(e, i).c_str())] = e;
  }
  ~MujocoRobot() override {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }

  std::string name() const override { return "mujoco"; }

  void reset(const VecX& q, const VecX& v) override {
    mj_resetData(m_, d_);
    store_in_user_slot();
    for (int j = 0; j < model_.nq(); ++j)
      if (qpos_[j] >= 0) {
        d_->qpos[qpos_[j]] = q[j];
        d_->qvel[dof_[j]] = v[j];
      }
    for (const auto& [g, adr] : ball_qpos_) set_ball(tree_.spherical[g], adr, ball_dof_.at(g), q, v);
    q_ = q;
    v_ = v;
    current_ = false;
  }

  void step(const VecX& u, double h) override {
    const int n = std::max(1, static_cast<int>(std::ceil(h / kMaxTimestep - 1e-9)));
    m_->opt.timestep = h / n;
    mju_zero(d_->qfrc_applied, m_->nv);
    for (int a = 0; a < model_.na(); ++a) d_->qfrc_applied[dof_[model_.actuated[a]]] = u[a];
    for (int i = 0; i < n; ++i) mj_step(m_, d_);
    current_ = false;
    for (int i = 0; i < m_->nv; ++i)
      if (!std::isfinite(d_->qvel[i])) throw NumericalError("MuJoCo: the state is not finite");
  }

  void state(VecX& q, VecX& v) override {
    read_cut_joints();
    q = q_;
    v = v_;
  }

  double loop_residual() override {
    read_cut_joints();
    return loop_position_residual(model_, q_, closure_);
  }

  std::string contact() override {
    read_cut_joints();  // mj_forward: the contacts of the current state
    for (int i = 0; i < d_->ncon; ++i) {
      const mjContact& c = d_->contact[i];
      if (c.dist <= 0.0)
        return fmt::format("{} and {}", entity_label(model_, obstacles_, geom_entity_.at(c.geom1)),
                           entity_label(model_, obstacles_, geom_entity_.at(c.geom2)));
    }
    return "";
  }

 private:
  // Tree joints straight from MuJoCo; each cut joint's angle and rate from
  // the orientations and angular velocities of its two links (the child's
  // is the parent's turned by q about the axis), continued from the last
  // value (no 2 pi jumps). Once per state: mj_forward brings the link poses
  // and velocities up to date with qpos and qvel.
  void read_cut_joints() {
    if (current_) return;
    current_ = true;
    mj_forward(m_, d_);
    read_joints();
  }
  // The same from the link poses and velocities MuJoCo holds.
  void read_joints() {
    for (int j = 0; j < model_.nq(); ++j)
      if (qpos_[j] >= 0) {
        q_[j] = d_->qpos[qpos_[j]];
        v_[j] = d_->qvel[dof_[j]];
      }
    for (int j : tree_.cut) {
      const Joint& joint = model_.joints[j];
      const Mat3 turn = rotation(body_[joint.parent]).transpose() * rotation(body_[joint.child]);
      const Vec3 sine(turn(2, 1) - turn(1, 2), turn(0, 2) - turn(2, 0), turn(1, 0) - turn(0, 1));
      const double value = std::atan2(0.5 * joint.axis.dot(sine), 0.5 * (turn.trace() - 1.0));
      q_[j] += wrap_angle(value - q_[j]);
      v_[j] = world_axis(joint).dot(omega(body_[joint.child]) - omega(body_[joint.parent]));
    }
    // Every spherical joint's angles and rates from its two links, as a cut joint's.
    for (const SphericalJoint& b : tree_.spherical) {
      const Mat3 parent = rotation(body_[b.parent]);
      set_spherical_angles(model_, b, parent.transpose() * rotation(body_[b.child]), q_);
      const Vec3 rates = spherical_rate_map(model_, b, q_)
                             .partialPivLu()
                             .solve(parent.transpose() * (omega(body_[b.child]) - omega(body_[b.parent])));
      for (int i = 0; i < 3; ++i) v_[b.joints[i]] = rates[i];
    }
  }
  // MuJoCo's passive forces of every stage of its integrator come here
  // (mjcb_passive; the robot is in its data's user slot): the damping of
  // the joints MuJoCo does not have as joints, the cut ones and the
  // spherical ones, as equal and opposite torques on their two links that
  // do the work -d_i v_i^2 of each of their angles. Held over whole steps,
  // they were first-order: 2.5e-3 rad off after 0.2 s on a damped platform.
  static void add_damping(const mjModel* m, mjData* d) {
    if (m->nuserdata < 1) return;
    MujocoRobot* robot = nullptr;
    std::memcpy(&robot, d->userdata, sizeof robot);
    if (robot && robot->damped_) robot->add_damping();
  }
  void add_damping() {
    read_joints();  // positions and velocities of this stage
    const auto apply = [&](const Vec3& torque, int child, int parent) {
      Vec3 force = Vec3::Zero(), point = Vec3::Zero(), opposite = -torque;
      mj_applyFT(m_, d_, force.data(), torque.data(), point.data(), body_[child], d_->qfrc_passive);
      mj_applyFT(m_, d_, force.data(), opposite.data(), point.data(), body_[parent], d_->qfrc_passive);
    };
    for (int j : tree_.cut) {
      const Joint& joint = model_.joints[j];
      if (joint.damping > 0) apply(-joint.damping * v_[j] * world_axis(joint), joint.child, joint.parent);
    }
    for (const SphericalJoint& b : tree_.spherical) {
      if (b.damping == 0) continue;
      Vec3 tau;  // on the three angles; the torque whose work they are: map^-T tau
      for (int i = 0; i < 3; ++i) tau[i] = -model_.joints[b.joints[i]].damping * v_[b.joints[i]];
      const Mat3 map = rotation(body_[b.parent]) * spherical_rate_map(model_, b, q_);
      apply(map.transpose().partialPivLu().solve(tau), b.child, b.parent);
    }
  }
  void store_in_user_slot() {
    MujocoRobot* self = this;
    std::memcpy(d_->userdata, &self, sizeof self);
  }

  // A ball in the tree at the three angles and rates: its quaternion turns
  // the body from its place in its MuJoCo parent; its rates are the body's
  // angular velocity relative to that parent, in the body's axes.
  void set_ball(const SphericalJoint& b, int qpos, int dof, const VecX& q, const VecX& v) {
    const Mat3 turn = spherical_rotation(model_, b, q);  // the child's, in the parent's axes
    Vec3 rates;
    for (int i = 0; i < 3; ++i) rates[i] = v[b.joints[i]];
    const Vec3 omega = spherical_rate_map(model_, b, q) * rates;  // the child's, in the parent's axes
    const bool forward = link_depth_[b.child] > link_depth_[b.parent];
    const Eigen::Quaterniond quat(forward ? turn : Mat3(turn.transpose()));
    const Vec3 w = forward ? Vec3(turn.transpose() * omega) : Vec3(-omega);
    d_->qpos[qpos] = quat.w();
    d_->qpos[qpos + 1] = quat.x();
    d_->qpos[qpos + 2] = quat.y();
    d_->qpos[qpos + 3] = quat.z();
    for (int k = 0; k < 3; ++k) d_->qvel[dof + k] = w[k];
  }
  Mat3 rotation(int body) const {  // xmat is row-major
    return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d_->xmat + 9 * body);
  }
  Vec3 omega(int body) const { return Eigen::Map<const Vec3>(d_->cvel + 6 * body); }  // world axes
  // A cut joint's axis in world axes: fixed in its parent link.
  Vec3 world_axis(const Joint& joint) const { return rotation(body_[joint.parent]) * joint.axis; }

  Model model_;
  Tree tree_;
  std::vector<Obstacle> obstacles_;
  ClosureData closure_;
  std::map<int, int> geom_entity_;  // MuJoCo geom id -> scene entity
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::map<int, int> qpos_, dof_;
  std::map<int, int> ball_qpos_, ball_dof_;  // of the balls in the tree, by spherical joint
  std::vector<int> link_depth_;              // MuJoCo's body depth of each link (-1: a cross link)
  std::vector<int> body_;
  VecX q_, v_;
  bool current_ = false;  // q_, v_ read from d_ since the last reset or step
  bool damped_ = false;   // a cut or spherical joint has damping
};

}  // namespace

std::unique_ptr<SimulatedRobot> make_mujoco_robot(const Model& model, const std::vector<Obstacle>& obstacles,
                                                  const CollisionSettings& collisions) {
  return std::make_unique<MujocoRobot>(model, spanning_tree(model, true), obstacles, collisions);
}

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
