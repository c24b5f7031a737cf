#include <kinoatlas/engine.hpp>
#include <kinoatlas/error.hpp>
#include <kinoatlas/projection.hpp>
#include <kinoatlas/simulation.hpp>

#include "mujoco_engine.hpp"

namespace kinoatlas {

namespace {

// kinoatlas's own dynamics: RK4 on (q, v), projected back onto the manifold.
class KinoatlasEngine final : public PhysicsEngine {
 public:
  explicit KinoatlasEngine(const Model& model) : model_(model), rk4_(model_), closure_(model_) {}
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

 private:
  Model model_;
  ProjectedRk4 rk4_;
  ClosureData closure_;
  VecX q_, v_;
};

}  // namespace

std::unique_ptr<PhysicsEngine> make_engine(const std::string& name, const Model& model,
                                           const std::string& field) {
  if (name == "kinoatlas") return std::make_unique<KinoatlasEngine>(model);
  if (name == "mujoco") return detail::make_mujoco_engine(model);
  throw InputError("command line", 0, field, "unknown engine '" + name + "' (kinoatlas or mujoco)");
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
