#include <kinoatlas/execution/mjcf_export.hpp>
#include <kinoatlas/execution/simulated_robot.hpp>
#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/model/constraint_projection.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>

#include <fmt/format.h>

#ifdef KINOATLAS_WITH_MUJOCO
#include "mujoco_robot.hpp"
#endif

namespace kinoatlas {

std::string model_mjcf(const Model& model, const VecX& pose) {
  if (pose.size() != model.nq()) throw InputError("", 0, "pose", fmt::format("needs {} coordinates", model.nq()));
  ClosureData closure(model);
  if (!(loop_position_residual(model, pose, closure) <= 1e-9))
    throw InputError("", 0, "pose", "does not close the loops: MuJoCo compiles each connect at the pose");
#ifdef KINOATLAS_WITH_MUJOCO
  return detail::mujoco_model_xml(model, pose);
#else
  throw InputError("", 0, "pose", "MJCF is written by the MuJoCo engine, which this kinoatlas is built without");
#endif
}

namespace {

// kinoatlas's own dynamics: RK4 on (q, v), projected back onto the manifold.
class ProjectedRk4Robot final : public SimulatedRobot {
 public:
  ProjectedRk4Robot(const Model& model, const std::vector<Obstacle>& obstacles, const CollisionSettings& collisions)
      : model_(model),
        obstacles_(obstacles),
        rk4_(model_),
        closure_(model_),
        collisions_(model_, obstacles_, collisions) {}
  std::string name() const override { return "kinoatlas"; }
  void reset(const VecX& q, const VecX& v) override {
    q_ = q;
    v_ = v;
  }
  void step(const VecX& u, double h) override { rk4_.step(model_, q_, v_, u, h); }
  void state(VecX& q, VecX& v) override {
    q = q_;
    v = v_;
  }
  double loop_residual() override { return loop_position_residual(model_, q_, closure_); }
  std::string contact() override {
    const Clearance c = collisions_.distance(q_);
    return c.distance <= 0.0 ? collisions_.pair_label(c.pair) : "";
  }

 private:
  Model model_;
  std::vector<Obstacle> obstacles_;
  ProjectedRk4 rk4_;
  ClosureData closure_;
  CollisionChecker collisions_;
  VecX q_, v_;
};

}  // namespace

bool engine_available(const std::string& name) {
#ifdef KINOATLAS_WITH_MUJOCO
  return name == "kinoatlas" || name == "mujoco";
#else
  return name == "kinoatlas";
#endif
}

std::unique_ptr<SimulatedRobot> make_simulated_robot(const std::string& name, const Model& model,
                                                     const std::vector<Obstacle>& obstacles,
                                                     const CollisionSettings& collisions) {
  if (name == "kinoatlas") return std::make_unique<ProjectedRk4Robot>(model, obstacles, collisions);
#ifdef KINOATLAS_WITH_MUJOCO
  if (name == "mujoco") return detail::make_mujoco_robot(model, obstacles, collisions);
#else
  if (name == "mujoco")
    throw InputError("", 0, "engine", "mujoco is not built in (this kinoatlas was built without MuJoCo)");
#endif
  throw InputError("", 0, "engine", "unknown engine '" + name + "' (kinoatlas or mujoco)");
}

Model with_scaled_masses(const Model& model, double factor) {
  Model scaled = model;
  for (Link& link : scaled.links) {
    link.mass *= factor;
    link.inertia *= factor;
  }
  for (Body& body : scaled.bodies) {
    body.mass *= factor;
    body.inertia *= factor;
  }
  return scaled;
}

}  // namespace kinoatlas
