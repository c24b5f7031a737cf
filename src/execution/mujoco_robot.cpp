// The mechanism simulated by MuJoCo (its MJCF from mujoco_mjcf.hpp).
#include <kinoatlas/collision/work_cell.hpp>
#include <kinoatlas/model/constraint_projection.hpp>
#include <kinoatlas/core/angle.hpp>
#include <kinoatlas/core/error.hpp>

#include "mujoco_mjcf.hpp"
#include "mujoco_robot.hpp"
#include "spherical_joint.hpp"

#include <mujoco/mujoco.h>

#include <unistd.h>

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <unordered_map>
#include <utility>

namespace kinoatlas::detail {

namespace {

// A spherical joint this close to its gimbal lock (the cosine of its second
// angle) has no rates.
constexpr double kGimbalCosine = 1e-6;
constexpr const char* kGimbalLock =
    "MuJoCo: a spherical joint reached its gimbal lock (its second angle a quarter turn), where its three angles "
    "have no rates";

class MujocoRobot final : public SimulatedRobot {
 public:
  MujocoRobot(const Model& model, Tree tree, const std::vector<Obstacle>& obstacles,
              const CollisionSettings& collisions)
      : model_(model), tree_(std::move(tree)), obstacles_(obstacles), closure_(model) {
    const std::string xml = engine_xml(model_, tree_, obstacles_, checked_pairs(model_, obstacles_, collisions));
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
    for (int j : tree_.cut) damped_ = damped_ || model_.joints[j].damping > 0;
    for (const SphericalJoint& b : tree_.spherical) damped_ = damped_ || b.damping > 0;
    if (damped_) {
      static std::once_flag installed;
      std::call_once(installed, [] { mjcb_passive = &MujocoRobot::add_damping; });
      const std::lock_guard<std::mutex> lock(damped_robots_mutex());
      damped_robots()[d_] = this;
    }
    // The compiler placed each connect's second anchor where body2 is at
    // qpos = 0, where our loops are open: put it at the joint's point.
    const std::vector<Connect> cs = connects(model_, tree_);
    for (std::size_t e = 0; e < cs.size(); ++e)
      for (int k = 0; k < 3; ++k) m_->eq_data[e * mjNEQDATA + 3 + k] = cs[e].child_anchor[k];
    for (int j = 0; j < model_.nq(); ++j) {
      qpos_[j] = tree_.in_tree[j] ? m_->jnt_qposadr[mj_name2id(m_, mjOBJ_JOINT, engine_joint_name(j).c_str())] : -1;
      dof_[j] = tree_.in_tree[j] ? m_->jnt_dofadr[mj_name2id(m_, mjOBJ_JOINT, engine_joint_name(j).c_str())] : -1;
    }
    for (std::size_t g = 0; g < tree_.spherical.size(); ++g) {
      if (!tree_.ball_in_tree[g]) continue;
      const int id = mj_name2id(m_, mjOBJ_JOINT, fmt::format("ball_{}", g).c_str());
      ball_qpos_[g] = m_->jnt_qposadr[id];
      ball_dof_[g] = m_->jnt_dofadr[id];
    }
    for (std::size_t l = 0; l < model_.links.size(); ++l)
      body_.push_back(mj_name2id(m_, mjOBJ_BODY, engine_body_name(static_cast<int>(l)).c_str()));
    q_ = VecX::Zero(model_.nq());
    v_ = VecX::Zero(model_.nq());
    const int entities = static_cast<int>(model_.links.size() + obstacles_.size());
    for (int e = 0; e < entities; ++e)
      for (std::size_t i = 0; i < entity_shapes(model_, obstacles_, e).size(); ++i)
        geom_entity_[mj_name2id(m_, mjOBJ_GEOM, geom_name(e, i).c_str())] = e;
  }
  ~MujocoRobot() override {
    if (damped_) {
      const std::lock_guard<std::mutex> lock(damped_robots_mutex());
      damped_robots().erase(d_);
    }
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }

  std::string name() const override { return "mujoco"; }

  void reset(const VecX& q, const VecX& v) override {
    mj_resetData(m_, d_);
    for (int j = 0; j < model_.nq(); ++j)
      if (qpos_[j] >= 0) {
        d_->qpos[qpos_[j]] = q[j];
        d_->qvel[dof_[j]] = v[j];
      }
    for (const auto& [g, adr] : ball_qpos_)
      set_ball(tree_.spherical[g], !tree_.ball_walked_backwards[g], adr, ball_dof_.at(g), q, v);
    q_ = q;
    v_ = v;
    current_ = false;
  }

  void step(const VecX& u, double h) override {
    const int n = std::max(1, static_cast<int>(std::ceil(h / kMaxTimestep - 1e-9)));
    m_->opt.timestep = h / n;
    mju_zero(d_->qfrc_applied, m_->nv);
    for (int a = 0; a < model_.na(); ++a) d_->qfrc_applied[dof_[model_.actuated[a]]] = u[a];
    for (int i = 0; i < n && !gimbal_lock_; ++i) mj_step(m_, d_);
    current_ = false;
    if (std::exchange(gimbal_lock_, false)) throw NumericalError(kGimbalLock);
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
    if (std::exchange(gimbal_lock_, false)) throw NumericalError(kGimbalLock);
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
      const Mat3 map = spherical_rate_map(model_, b, q_);
      // |det| is the cosine of the second angle: at the lock the three rates are not defined.
      gimbal_lock_ = gimbal_lock_ || !(std::abs(map.determinant()) > kGimbalCosine);
      const Vec3 rates =
          map.partialPivLu().solve(parent.transpose() * (omega(body_[b.child]) - omega(body_[b.parent])));
      for (int i = 0; i < 3; ++i) v_[b.joints[i]] = rates[i];
    }
  }
  // MuJoCo's passive forces of every stage of its integrator come here
  // (mjcb_passive, one for the process: only the damped robots' data, by
  // their address, get anything; a model MuJoCo loads otherwise, a user's
  // file read by the importer, is left alone): the damping of
  // the joints MuJoCo does not have as joints, the cut ones and the
  // spherical ones, as equal and opposite torques on their two links that
  // do the work -d_i v_i^2 of each of their angles. Held over whole steps,
  // they were first-order: 2.5e-3 rad off after 0.2 s on a damped platform.
  static void add_damping(const mjModel*, mjData* d) {
    MujocoRobot* robot = nullptr;
    {
      const std::lock_guard<std::mutex> lock(damped_robots_mutex());
      const auto found = damped_robots().find(d);
      if (found != damped_robots().end()) robot = found->second;
    }
    if (robot) robot->add_damping();
  }
  static std::unordered_map<const mjData*, MujocoRobot*>& damped_robots() {
    static std::unordered_map<const mjData*, MujocoRobot*> robots;
    return robots;
  }
  static std::mutex& damped_robots_mutex() {
    static std::mutex mutex;
    return mutex;
  }
  void add_damping() {
    read_joints();             // positions and velocities of this stage
    if (gimbal_lock_) return;  // step() reports it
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
  // A ball in the tree at the three angles and rates: its quaternion turns
  // the body from its place in its MuJoCo parent (the child's link, or the
  // parent's when walked backwards); its rates are the body's angular
  // velocity relative to that parent, in the body's axes.
  void set_ball(const SphericalJoint& b, bool forward, int qpos, int dof, const VecX& q, const VecX& v) {
    const Mat3 turn = spherical_rotation(model_, b, q);  // the child's, in the parent's axes
    Vec3 rates;
    for (int i = 0; i < 3; ++i) rates[i] = v[b.joints[i]];
    const Vec3 omega = spherical_rate_map(model_, b, q) * rates;  // the child's, in the parent's axes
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
  std::vector<int> body_;
  VecX q_, v_;
  bool current_ = false;      // q_, v_ read from d_ since the last reset or step
  bool damped_ = false;       // a cut or spherical joint has damping
  bool gimbal_lock_ = false;  // a spherical joint was read at its lock (by a stage of the last step)
};

}  // namespace

std::unique_ptr<SimulatedRobot> make_mujoco_robot(const Model& model, const std::vector<Obstacle>& obstacles,
                                                  const CollisionSettings& collisions) {
  return std::make_unique<MujocoRobot>(model, spanning_tree(model, true), obstacles, collisions);
}

}  // namespace kinoatlas::detail
