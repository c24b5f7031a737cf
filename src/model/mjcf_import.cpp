// MJCF through MuJoCo's compiler, into the model format (docs/MJCF.md).
// The compiled model is posed at qpos = 0, where kinoatlas describes a
// mechanism (every link frame world-aligned, docs/MODEL_FORMAT.md): a
// MuJoCo body's frame there is the link frame, its joints turn or slide
// it about their world axes and anchors, and a connect's two anchors are
// the two points of a cut joint.
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/core/types.hpp>
#include <kinoatlas/model/mjcf_import.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

#ifdef KINOATLAS_WITH_MUJOCO
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <vector>
#endif

namespace kinoatlas {

#ifndef KINOATLAS_WITH_MUJOCO

bool mjcf_available() { return false; }
std::string mjcf_model_yaml(const std::string& path) {
  throw InputError(path, 0, "model", "this kinoatlas is built without MuJoCo, which reads MJCF");
}

#else

bool mjcf_available() { return true; }

namespace {

constexpr const char* kPrefix = "kinoatlas:";
constexpr double kNoVelocityLimit = 1e6;  // the model format's largest number: MuJoCo has no such limit
constexpr double kFlat = 1e-9;            // parallel, perpendicular, in one plane

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
std::string num(double x) { return fmt::format("{:.17g}", x); }

Vec3 vec(const mjtNum* p) { return {p[0], p[1], p[2]}; }
Mat3 mat(const mjtNum* p) { return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(p); }

struct LinkOut {
  std::string name;
  Vec3 origin = Vec3::Zero();  // world, at qpos = 0
  double mass = 0.0;
  Vec3 com = Vec3::Zero();      // world
  Mat3 inertia = Mat3::Zero();  // about com, world axes
  std::vector<std::string> shapes;
  int tree_joint = -1;  // the joint to its parent in the spanning tree
  int parent = -1;
};

struct JointOut {
  std::string name;
  bool prismatic = false;
  int parent = 0, child = 0;                                                             // links
  Vec3 parent_anchor = Vec3::Zero(), child_anchor = Vec3::Zero(), axis = Vec3::UnitZ();  // world
  double damping = 0.0, velocity_limit = kNoVelocityLimit;
  std::optional<double> lower, upper;
  std::optional<double> effort_limit;  // actuated
  bool cut = false;
};

struct LoadOut {
  std::string name;
  int link = 0;
  double mass = 0.0;
  Vec3 com = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();
};

std::vector<std::vector<std::string>> split_loops(const std::string& text);

class MjcfImport {
 public:
  explicit MjcfImport(std::string path) : path_(std::move(path)) {}

  std::string read() {
    load();
    refuse_unsupported();
    find_plane();
    make_links();
    make_geoms_and_sites();
    make_cut_joints();
    read_actuators();
    read_custom();
    return yaml();
  }

 private:
  [[noreturn]] void fail(const std::string& element, const std::string& problem) const {
    throw InputError(path_, 0, element, problem);
  }
  std::string name_of(mjtObj type, int id, const std::string& fallback) const {
    const char* n = mj_id2name(m_.get(), type, id);
    return n && *n ? n : fallback;
  }
  std::string body_name(int b) const { return name_of(mjOBJ_BODY, b, fmt::format("body{}", b)); }
  std::string joint_name(int j) const { return name_of(mjOBJ_JOINT, j, fmt::format("joint{}", j)); }

  void load();
  void refuse_unsupported() const;
  void refuse_joint_properties(int j) const;
  void find_plane();
  void make_links();
  void add_body_joints(int b, int parent_link);
  void make_geoms_and_sites();
  std::string shape(int g) const;
  void make_cut_joints();
  void add_cut_joint(const std::string& name, int b1, int b2, const Vec3& a1, const Vec3& a2, const Vec3& axis);
  void read_actuators();
  double effort_limit(int i, const std::string& name) const;
  void read_custom();
  void custom_numeric(const std::string& key, const mjtNum* data, int size);
  JointOut& joint_named(const std::string& name, const std::string& element);
  std::vector<std::vector<std::string>> loops() const;
  std::vector<int> link_path_to_base(int link) const;
  JointOut as_written(JointOut j) const;
  std::string yaml() const;
  std::string point(const Vec3& world, int link) const;
  std::string direction(const Vec3& world) const;
  std::string inertia(const Mat3& world) const;
  std::string joint_yaml(const JointOut& j) const;
  std::string link_yaml(const LinkOut& l) const;

  std::string path_;
  std::unique_ptr<mjModel, void (*)(mjModel*)> m_{nullptr, mj_deleteModel};
  std::unique_ptr<mjData, void (*)(mjData*)> d_{nullptr, mj_deleteData};
  bool planar_ = false;
  Mat3 rotation_ = Mat3::Identity();  // world -> the model's frame (planar: the plane's normal to z)
  Vec3 normal_ = Vec3::UnitZ();       // planar: the first hinge's axis
  std::vector<LinkOut> links_;
  std::vector<JointOut> joints_;
  std::vector<LoadOut> loads_;
  std::vector<int> body_link_;
  std::optional<std::pair<int, Vec3>> end_effector_;
  std::vector<std::string> order_, working_mode_, reversed_;
  std::vector<std::vector<std::string>> given_loops_;
};

void MjcfImport::load() {
  char error[1000] = "";
  m_.reset(mj_loadXML(path_.c_str(), nullptr, error, sizeof(error)));
  if (!m_) {
    std::string message = error;
    std::replace(message.begin(), message.end(), '\n', ' ');
    fail("(mjcf)", fmt::format("MuJoCo cannot compile it: {}", message));
  }
  d_.reset(mj_makeData(m_.get()));
  mju_zero(d_->qpos, m_->nq);  // the posture the model format describes (not qpos0: joints' ref)
  mj_kinematics(m_.get(), d_.get());
}

void MjcfImport::refuse_unsupported() const {
  const mjModel& m = *m_;
  for (int j = 0; j < m.njnt; ++j) refuse_joint_properties(j);
  if (m.ntendon > 0) fail("tendon", fmt::format("'{}': kinoatlas has no tendons", name_of(mjOBJ_TENDON, 0, "tendon0")));
  for (int e = 0; e < m.neq; ++e) {
    const std::string name = name_of(mjOBJ_EQUALITY, e, fmt::format("equality{}", e));
    if (m.eq_type[e] != mjEQ_CONNECT)
      fail("equality", fmt::format("'{}': only connect closes a loop in kinoatlas (weld, joint, tendon and distance "
                                   "equalities are not read)",
                                   name));
    if (!m.eq_active[e]) fail("equality", fmt::format("'{}': an inactive connect: give the loops that hold", name));
  }
  if (m.npair > 0 || m.nexclude > 0)
    fail("contact",
         "kinoatlas simulates no contacts: the pairs a motion keeps clear of are the problem's "
         "(docs/COLLISIONS.md)");
  if (m.nmocap > 0) fail("body", "mocap bodies: kinoatlas has no bodies moved from outside");
}

void MjcfImport::refuse_joint_properties(int j) const {
  const mjModel& m = *m_;
  const std::string name = joint_name(j);
  if (m.jnt_type[j] == mjJNT_FREE || m.jnt_type[j] == mjJNT_BALL)
    fail("joint", fmt::format("'{}' is a {} joint: kinoatlas joints have one coordinate (hinge or slide; a ball "
                              "joint as three hinges)",
                              name, m.jnt_type[j] == mjJNT_FREE ? "free" : "ball"));
  const int dof = m.jnt_dofadr[j];
  if (m.dof_armature[dof] != 0) fail("joint", fmt::format("'{}': armature is not in kinoatlas' dynamics", name));
  if (m.dof_frictionloss[dof] != 0)
    fail("joint", fmt::format("'{}': friction loss is not in kinoatlas' dynamics", name));
  if (m.jnt_stiffness[j] != 0) fail("joint", fmt::format("'{}': joint springs are not in kinoatlas' dynamics", name));
}

// A mechanism whose hinges are all parallel, whose slides and gravity lie
// across them and whose anchors lie in one plane is planar: the model's
// frame turns that plane's normal to z.
void MjcfImport::find_plane() {
  const mjModel& m = *m_;
  std::optional<Vec3> normal;
  std::vector<Vec3> anchors;
  for (int j = 0; j < m.njnt; ++j)
    if (m.jnt_type[j] == mjJNT_HINGE) {
      if (!normal) normal = vec(d_->xaxis + 3 * j);
      anchors.push_back(vec(d_->xanchor + 3 * j));
    }
  if (!normal) return;
  Vec3 n = *normal;
  bool flat = std::abs(vec(m.opt.gravity).dot(n)) <= kFlat * (1 + vec(m.opt.gravity).norm());
  for (int j = 0; j < m.njnt; ++j) {
    const Vec3 a = vec(d_->xaxis + 3 * j);
    flat = flat && (m.jnt_type[j] == mjJNT_HINGE ? a.cross(n).norm() <= kFlat : std::abs(a.dot(n)) <= kFlat);
  }
  for (int e = 0; e < m.neq; ++e)
    anchors.push_back(vec(d_->xpos + 3 * m.eq_obj1id[e]) +
                      mat(d_->xmat + 9 * m.eq_obj1id[e]) * vec(m.eq_data + mjNEQDATA * e));
  for (const Vec3& p : anchors) flat = flat && std::abs((p - anchors.front()).dot(n)) <= kFlat;
  if (!flat) return;
  planar_ = true;
  normal_ = n;
  if (n.z() < 0) n = -n;
  if (std::abs(n.z()) < kFlat) {  // a vertical plane: its normal to -z, the world's z (up) to y
    rotation_.row(0) = n.cross(Vec3::UnitZ()).normalized();
    rotation_.row(1) = Vec3::UnitZ();
    rotation_.row(2) = -n;
  } else {
    rotation_ = Eigen::Quaterniond::FromTwoVectors(n, Vec3::UnitZ()).toRotationMatrix();
  }
}

void MjcfImport::make_links() {
  const mjModel& m = *m_;
  LinkOut base;
  base.name = "world";
  links_.push_back(base);
  body_link_.assign(m.nbody, 0);
  for (int b = 1; b < m.nbody; ++b) {
    const int parent = body_link_[m.body_parentid[b]];
    const Vec3 com = vec(d_->xipos + 3 * b);
    const Mat3 axes = mat(d_->ximat + 9 * b);
    const Mat3 inertia = axes * vec(m.body_inertia + 3 * b).asDiagonal() * axes.transpose();
    if (m.body_jntnum[b] == 0) {  // welded to its parent: a load on the parent's link
      body_link_[b] = parent;
      if (m.body_mass[b] > 0) loads_.push_back({body_name(b), parent, m.body_mass[b], com, inertia});
      continue;
    }
    add_body_joints(b, parent);
    LinkOut& link = links_.back();
    link.mass = m.body_mass[b];
    link.com = com;
    link.inertia = inertia;
  }
}

// A body's joints, in MuJoCo's order, each turning the frame the one
// before left: a massless link between two of them (as a universal joint's
// cross in the model format).
void MjcfImport::add_body_joints(int b, int parent_link) {
  const mjModel& m = *m_;
  std::set<std::string> names;
  for (const LinkOut& l : links_) names.insert(l.name);
  for (int k = 0; k < m.body_jntnum[b]; ++k) {
    const int j = m.body_jntadr[b] + k;
    const bool last = k + 1 == m.body_jntnum[b];
    std::string name = last ? body_name(b) : joint_name(j) + "_link";
    while (names.count(name)) name += "_";
    names.insert(name);
    LinkOut link;
    link.name = name;
    link.origin = vec(d_->xpos + 3 * b);
    link.parent = parent_link;
    link.tree_joint = static_cast<int>(joints_.size());
    links_.push_back(link);
    JointOut joint;
    joint.name = joint_name(j);
    joint.prismatic = m.jnt_type[j] == mjJNT_SLIDE;
    joint.parent = parent_link;
    joint.child = static_cast<int>(links_.size()) - 1;
    joint.parent_anchor = joint.child_anchor = vec(d_->xanchor + 3 * j);
    joint.axis = vec(d_->xaxis + 3 * j);
    joint.damping = m.dof_damping[m.jnt_dofadr[j]];
    if (m.jnt_limited[j]) {
      joint.lower = m.jnt_range[2 * j];
      joint.upper = m.jnt_range[2 * j + 1];
    }
    joints_.push_back(joint);
    parent_link = joint.child;
  }
  body_link_[b] = parent_link;
}

void MjcfImport::make_geoms_and_sites() {
  const mjModel& m = *m_;
  for (int g = 0; g < m.ngeom; ++g) links_[body_link_[m.geom_bodyid[g]]].shapes.push_back(shape(g));
  for (int s = 0; s < m.nsite; ++s)
    if (name_of(mjOBJ_SITE, s, "") == "end_effector")
      end_effector_ = std::pair{body_link_[m.site_bodyid[s]], vec(d_->site_xpos + 3 * s)};
}

// A geom as a link shape, in the link's frame (its points relative to the
// link's origin, in the model's axes).
std::string MjcfImport::shape(int g) const {
  const mjModel& m = *m_;
  const int link = body_link_[m.geom_bodyid[g]];
  const Vec3 c = vec(d_->geom_xpos + 3 * g), z = mat(d_->geom_xmat + 9 * g).col(2);
  const mjtNum* size = m.geom_size + 3 * g;
  const std::string name = name_of(mjOBJ_GEOM, g, fmt::format("geom{}", g));
  switch (m.geom_type[g]) {
    case mjGEOM_SPHERE:
      return fmt::format("{{shape: sphere, center: {}, radius: {}}}", point(c, link), num(size[0]));
    case mjGEOM_CAPSULE:
      return fmt::format("{{shape: capsule, from: {}, to: {}, radius: {}}}", point(c - size[1] * z, link),
                         point(c + size[1] * z, link), num(size[0]));
    case mjGEOM_CYLINDER:
      if (planar_) break;
      return fmt::format("{{shape: cylinder, center: {}, axis: {}, radius: {}, length: {}}}", point(c, link),
                         direction(z), num(size[0]), num(2 * size[1]));
    case mjGEOM_BOX: {
      const Mat3 r = rotation_ * mat(d_->geom_xmat + 9 * g);
      if ((r.col(2) - Vec3::UnitZ()).norm() > kFlat) break;  // the model format turns boxes about z alone
      return fmt::format("{{shape: box, center: {}, size: [{}, {}, {}], angle: {}}}", point(c, link), num(2 * size[0]),
                         num(2 * size[1]), num(2 * size[2]), num(std::atan2(r(1, 0), r(0, 0))));
    }
    default:
      break;
  }
  fail("geom", fmt::format("'{}': kinoatlas shapes are spheres, capsules, boxes turned about z and (in space) "
                           "cylinders",
                           name));
}

// Every connect closes a loop. In the plane one connect is a hinge about
// the normal; in space a hinge is two connects of the same two bodies, and
// its axis the line through their anchors (as the MuJoCo engine writes it).
void MjcfImport::make_cut_joints() {
  const mjModel& m = *m_;
  auto anchor = [&](int body, const mjtNum* local) {
    return Vec3(vec(d_->xpos + 3 * body) + mat(d_->xmat + 9 * body) * vec(local));
  };
  std::vector<bool> used(m.neq, false);
  for (int e = 0; e < m.neq; ++e) {
    if (used[e]) continue;
    const int b1 = m.eq_obj1id[e], b2 = m.eq_obj2id[e];
    const std::string name = name_of(mjOBJ_EQUALITY, e, fmt::format("connect{}", e));
    const Vec3 a1 = anchor(b1, m.eq_data + mjNEQDATA * e), a2 = anchor(b2, m.eq_data + mjNEQDATA * e + 3);
    if (planar_) {
      add_cut_joint(name, b1, b2, a1, a2, normal_);  // turning as the file's hinges do
      continue;
    }
    int second = -1;
    for (int f = e + 1; f < m.neq; ++f)
      if (!used[f] && std::minmax(m.eq_obj1id[f], m.eq_obj2id[f]) == std::minmax(b1, b2)) {
        if (second >= 0)
          fail("equality",
               fmt::format("'{}': more than two connects join '{}' and '{}'", name, body_name(b1), body_name(b2)));
        second = f;
      }
    if (second < 0)
      fail("equality", fmt::format("'{}': one connect in space is a ball joint; a hinge is two connects along its "
                                   "axis (docs/MJCF.md)",
                                   name));
    used[second] = true;
    const bool same = m.eq_obj1id[second] == b1;
    const Vec3 b = anchor(b1, m.eq_data + mjNEQDATA * second + (same ? 0 : 3));
    if ((b - a1).norm() < 1e-9) fail("equality", fmt::format("'{}': the two connects share their anchor", name));
    add_cut_joint(name, b1, b2, a1, a2, (b - a1).normalized());
  }
}

void MjcfImport::add_cut_joint(const std::string& name, int b1, int b2, const Vec3& a1, const Vec3& a2,
                               const Vec3& axis) {
  for (const JointOut& j : joints_)
    if (j.name == name) fail("equality", fmt::format("'{}': a joint has this name already", name));
  if (body_link_[b1] == body_link_[b2]) fail("equality", fmt::format("'{}' joins two bodies of one rigid link", name));
  JointOut joint;
  joint.name = name;
  joint.parent = body_link_[b1];
  joint.child = body_link_[b2];
  joint.parent_anchor = a1;
  joint.child_anchor = a2;
  joint.axis = axis;
  joint.cut = true;
  joints_.push_back(joint);
}

// Motors on a joint: u is the joint's force, gear x gain x ctrl.
void MjcfImport::read_actuators() {
  const mjModel& m = *m_;
  for (int i = 0; i < m.nu; ++i) {
    const std::string name = name_of(mjOBJ_ACTUATOR, i, fmt::format("actuator{}", i));
    if (m.actuator_trntype[i] != mjTRN_JOINT || m.actuator_dyntype[i] != mjDYN_NONE ||
        m.actuator_gaintype[i] != mjGAIN_FIXED || m.actuator_biastype[i] != mjBIAS_NONE)
      fail("actuator", fmt::format("'{}': kinoatlas reads motors on a joint (force = gear x ctrl)", name));
    JointOut& joint = joint_named(joint_name(m.actuator_trnid[2 * i]), "actuator");
    if (joint.effort_limit) fail("actuator", fmt::format("'{}': a second actuator on joint '{}'", name, joint.name));
    joint.effort_limit = effort_limit(i, name);
  }
}

double MjcfImport::effort_limit(int i, const std::string& name) const {
  const mjModel& m = *m_;
  const double scale = std::abs(m.actuator_gear[6 * i] * m.actuator_gainprm[mjNGAIN * i]);
  auto symmetric = [&](const mjtNum* range, const char* what) {
    if (range[0] != -range[1] || range[1] <= 0)
      fail("actuator", fmt::format("'{}': kinoatlas' effort limits are symmetric: {} [{}, {}]", name, what,
                                   num(range[0]), num(range[1])));
    return range[1];
  };
  std::optional<double> limit;
  if (m.actuator_forcelimited[i])
    limit = scale / std::abs(m.actuator_gainprm[mjNGAIN * i]) * symmetric(m.actuator_forcerange + 2 * i, "forcerange");
  if (m.actuator_ctrllimited[i]) {
    const double by_ctrl = scale * symmetric(m.actuator_ctrlrange + 2 * i, "ctrlrange");
    limit = limit ? std::min(*limit, by_ctrl) : by_ctrl;
  }
  if (!limit || *limit <= 0)
    fail("actuator", fmt::format("'{}': needs a ctrlrange or forcerange (an effort limit)", name));
  return *limit;
}

JointOut& MjcfImport::joint_named(const std::string& name, const std::string& element) {
  for (JointOut& j : joints_)
    if (j.name == name) return j;
  fail(element, fmt::format("no joint '{}'", name));
}

// kinoatlas' own settings, which MJCF has no place for, as custom fields
// named kinoatlas:...; a user's other custom fields are theirs.
void MjcfImport::read_custom() {
  const mjModel& m = *m_;
  for (int i = 0; i < m.nnumeric; ++i)
    custom_numeric(name_of(mjOBJ_NUMERIC, i, ""), m.numeric_data + m.numeric_adr[i], m.numeric_size[i]);
  for (int i = 0; i < m.ntext; ++i) {
    const std::string key = name_of(mjOBJ_TEXT, i, "");
    if (key.rfind(kPrefix, 0) != 0) continue;
    std::vector<std::string> words;
    std::istringstream text(m.text_data + m.text_adr[i]);
    for (std::string w; text >> w;) words.push_back(w);
    if (key == "kinoatlas:coordinates")
      order_ = words;
    else if (key == "kinoatlas:working_mode")
      working_mode_ = words;
    else if (key == "kinoatlas:reversed")
      reversed_ = words;
    else if (key == "kinoatlas:loops")
      given_loops_ = split_loops(m.text_data + m.text_adr[i]);
    else
      fail("custom", fmt::format("text '{}': not a kinoatlas setting (docs/MJCF.md)", key));
  }
}

void MjcfImport::custom_numeric(const std::string& key, const mjtNum* data, int size) {
  if (key.rfind(kPrefix, 0) != 0) return;
  const auto colon = key.find(':', std::string(kPrefix).size());
  const std::string setting = key.substr(0, colon), joint = colon == std::string::npos ? "" : key.substr(colon + 1);
  const int wanted = setting == "kinoatlas:range" ? 2 : setting == "kinoatlas:axis" ? 3 : 1;
  if (setting != "kinoatlas:velocity_limit" && setting != "kinoatlas:damping" && setting != "kinoatlas:range" &&
      setting != "kinoatlas:axis")
    fail("custom", fmt::format("numeric '{}': not a kinoatlas setting (docs/MJCF.md)", key));
  if (size != wanted) fail("custom", fmt::format("numeric '{}': needs {} number(s)", key, wanted));
  JointOut& j = joint_named(joint, "custom");
  if (setting == "kinoatlas:velocity_limit") {
    j.velocity_limit = data[0];
    return;
  }
  if (!j.cut) fail("custom", fmt::format("numeric '{}': joint '{}' has its own in MJCF", key, joint));
  if (setting == "kinoatlas:damping") {
    j.damping = data[0];
  } else if (setting == "kinoatlas:axis") {  // a connect's turning sense; in space along its anchors
    const Vec3 axis = vec(data).normalized();
    if (!(axis.cross(j.axis).norm() <= 1e-6))
      fail("custom", fmt::format("numeric '{}': not the axis of the connects of '{}'", key, joint));
    j.axis = axis;
  } else {
    j.lower = data[0];
    j.upper = data[1];
  }
}

// "a b c; d e" -> the loops' joint names.
std::vector<std::vector<std::string>> split_loops(const std::string& text) {
  std::vector<std::vector<std::string>> loops(1);
  std::istringstream in(text);
  for (std::string w; in >> w;) {
    const bool ends = w.back() == ';';
    if (ends) w.pop_back();
    if (!w.empty()) loops.back().push_back(w);
    if (ends) loops.emplace_back();
  }
  if (loops.back().empty()) loops.pop_back();
  return loops;
}

// A joint the file's kinoatlas:reversed names was walked from its child
// when MuJoCo's tree was made: its parent and child as the model had them.
JointOut MjcfImport::as_written(JointOut j) const {
  if (std::find(reversed_.begin(), reversed_.end(), j.name) == reversed_.end()) return j;
  std::swap(j.parent, j.child);
  std::swap(j.parent_anchor, j.child_anchor);
  j.axis = -j.axis;
  return j;
}

std::vector<int> MjcfImport::link_path_to_base(int link) const {
  std::vector<int> path{link};
  while (links_[path.back()].parent >= 0) path.push_back(links_[path.back()].parent);
  return path;
}

// Each cut joint's cycle: up the tree from its parent link to the common
// ancestor, down to its child link, and across it.
std::vector<std::vector<std::string>> MjcfImport::loops() const {
  std::vector<std::vector<std::string>> out;
  for (const JointOut& c : joints_) {
    if (!c.cut) continue;
    std::vector<int> up = link_path_to_base(c.parent), down = link_path_to_base(c.child);
    while (up.size() > 1 && down.size() > 1 && up[up.size() - 2] == down[down.size() - 2]) {
      up.pop_back();
      down.pop_back();
    }
    std::vector<std::string> loop;
    for (std::size_t i = 0; i + 1 < up.size(); ++i) loop.push_back(joints_[links_[up[i]].tree_joint].name);
    for (std::size_t i = down.size() - 1; i-- > 0;) loop.push_back(joints_[links_[down[i]].tree_joint].name);
    loop.push_back(c.name);
    out.push_back(loop);
  }
  return out;
}

std::string MjcfImport::point(const Vec3& world, int link) const {
  const Vec3 p = rotation_ * (world - links_[link].origin);
  return planar_ ? fmt::format("[{}, {}]", num(p.x()), num(p.y()))
                 : fmt::format("[{}, {}, {}]", num(p.x()), num(p.y()), num(p.z()));
}

std::string MjcfImport::direction(const Vec3& world) const {
  const Vec3 d = rotation_ * world.normalized();
  return planar_ ? fmt::format("[{}, {}]", num(d.x()), num(d.y()))
                 : fmt::format("[{}, {}, {}]", num(d.x()), num(d.y()), num(d.z()));
}

std::string MjcfImport::inertia(const Mat3& world) const {
  Mat3 i = rotation_ * world * rotation_.transpose();
  i = 0.5 * (i + i.transpose()).eval();
  if (planar_) return num(i(2, 2));
  return fmt::format("[[{}, {}, {}], [{}, {}, {}], [{}, {}, {}]]", num(i(0, 0)), num(i(0, 1)), num(i(0, 2)),
                     num(i(1, 0)), num(i(1, 1)), num(i(1, 2)), num(i(2, 0)), num(i(2, 1)), num(i(2, 2)));
}

std::string MjcfImport::joint_yaml(const JointOut& j) const {
  std::string axis;
  if (j.prismatic)
    axis = "direction: " + direction(j.axis);
  else if (planar_)
    axis = (rotation_ * j.axis).z() > 0 ? "axis: z" : "axis: -z";
  else
    axis = "axis: " + direction(j.axis);
  std::string text = fmt::format(
      "  - {{name: {}, type: {}, {}, parent: {}, parent_point: {}, child: {}, child_point: {}, damping: {}, "
      "velocity_limit: {}",
      quoted(j.name), j.prismatic ? "prismatic" : "revolute", axis, quoted(links_[j.parent].name),
      point(j.parent_anchor, j.parent), quoted(links_[j.child].name), point(j.child_anchor, j.child), num(j.damping),
      num(j.velocity_limit));
  if (j.lower) text += fmt::format(", position_limits: [{}, {}]", num(*j.lower), num(*j.upper));
  if (j.effort_limit) text += fmt::format(", actuated: true, effort_limit: {}", num(*j.effort_limit));
  return text + "}\n";
}

std::string MjcfImport::link_yaml(const LinkOut& l) const {
  const int index = static_cast<int>(&l - links_.data());
  std::string text = fmt::format("  - name: {}\n    mass: {}\n    com: {}\n    inertia: {}\n", quoted(l.name),
                                 num(l.mass), point(l.com, index), inertia(l.inertia));
  if (!l.shapes.empty()) text += fmt::format("    shapes:\n      - {}\n", fmt::join(l.shapes, "\n      - "));
  return text;
}

std::string MjcfImport::yaml() const {
  const std::string name = *m_->names ? m_->names : std::filesystem::path(path_).stem().string();
  const Vec3 g = rotation_ * vec(m_->opt.gravity);
  std::string text = fmt::format("# read from MJCF through MuJoCo's compiler (docs/MJCF.md)\nname: {}\nspace: {}\n",
                                 quoted(name), planar_ ? "planar" : "spatial");
  text += planar_ ? fmt::format("gravity: [{}, {}]\n", num(g.x()), num(g.y()))
                  : fmt::format("gravity: [{}, {}, {}]\n", num(g.x()), num(g.y()), num(g.z()));
  text += "base:\n  name: \"world\"\n";
  if (!links_[0].shapes.empty()) text += fmt::format("  shapes:\n    - {}\n", fmt::join(links_[0].shapes, "\n    - "));
  text += "links:\n";
  for (std::size_t l = 1; l < links_.size(); ++l) text += link_yaml(links_[l]);
  text += "joints:\n";
  std::vector<const JointOut*> order;
  for (const std::string& n : order_)
    for (const JointOut& j : joints_)
      if (j.name == n) order.push_back(&j);
  if (order_.empty())
    for (const JointOut& j : joints_) order.push_back(&j);
  else if (order.size() != joints_.size() || order_.size() != joints_.size())
    fail("custom", "text 'kinoatlas:coordinates': must name every joint (and connect) once");
  for (const JointOut* j : order) text += joint_yaml(as_written(*j));
  const auto cycles = given_loops_.empty() ? loops() : given_loops_;
  if (!cycles.empty()) text += "loops:\n";
  for (const auto& loop : cycles) {
    std::vector<std::string> names;
    for (const auto& n : loop) names.push_back(quoted(n));
    text += fmt::format("  - [{}]\n", fmt::join(names, ", "));
  }
  if (!loads_.empty()) text += "loads:\n";
  for (const LoadOut& l : loads_)
    text += fmt::format("  - {{name: {}, link: {}, mass: {}, com: {}, inertia: {}}}\n", quoted(l.name),
                        quoted(links_[l.link].name), num(l.mass), point(l.com, l.link), inertia(l.inertia));
  if (end_effector_)
    text += fmt::format("end_effector: {{link: {}, point: {}}}\n", quoted(links_[end_effector_->first].name),
                        point(end_effector_->second, end_effector_->first));
  if (!working_mode_.empty()) {
    std::vector<std::string> names;
    for (const auto& n : working_mode_) names.push_back(quoted(n));
    text += fmt::format("working_mode: [{}]\n", fmt::join(names, ", "));
  }
  return text;
}

}  // namespace

std::string mjcf_model_yaml(const std::string& path) { return MjcfImport(path).read(); }

#endif

}  // namespace kinoatlas
