#pragma once
/// @file
/// The simulated robot a controller runs against ("the truth"), behind one
/// interface: kinoatlas's own constrained dynamics (projected RK4), or MuJoCo
/// (docs/EXECUTION.md). Both speak kinoatlas coordinates (q, v) and take the
/// actuator forces u in the order of model.actuated.

#include <kinoatlas/collision/work_cell.hpp>
#include <kinoatlas/model/model.hpp>

#include <memory>
#include <string>

namespace kinoatlas {

class SimulatedRobot {
 public:
  virtual ~SimulatedRobot() = default;
  virtual std::string name() const = 0;
  /// (q, v) must lie on the constraint manifold.
  virtual void reset(const VecX& q, const VecX& v) = 0;
  /// Advances by h seconds under u. Throws NumericalError when it cannot.
  virtual void step(const VecX& u, double h) = 0;
  virtual void state(VecX& q, VecX& v) = 0;
  /// ||(x, y) rows of Phi(q)|| at the current state, m: how far the loops
  /// have opened (MuJoCo's equality constraints are soft).
  virtual double loop_residual() = 0;
  /// The first checked pair in contact at the current state ("link 'link3'
  /// and obstacle 'crate'"), or "" when none touches.
  virtual std::string contact() = 0;
};

/// "kinoatlas" or "mujoco"; InputError (field "engine") for another name, an
/// engine this build does not have (engine_available), or a model the
/// engine cannot represent. Keeps a copy of the model and of the work cell,
/// whose checked pairs it reports contacts of (MuJoCo: as contact pairs of
/// geoms, which also push back).
std::unique_ptr<SimulatedRobot> make_simulated_robot(const std::string& name, const Model& model,
                                                     const std::vector<Obstacle>& obstacles = {},
                                                     const CollisionSettings& collisions = {});
bool engine_available(const std::string& name);

/// The same mechanism with every mass and inertia (links and loads) scaled by
/// `factor`: a robot whose model is wrong by (factor - 1).
Model with_scaled_masses(const Model& model, double factor);
/// The range of a simulated robot's mass error (masses scaled by 1 + it).
inline constexpr double kMinMassError = -0.9, kMaxMassError = 10.0;

}  // namespace kinoatlas
