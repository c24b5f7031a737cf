#pragma once
// Moving a state onto the constraint manifold {Phi(q) = 0, Phi_q v = 0}.

#include <kinoatlas/closure.hpp>

#include <string>

namespace kinoatlas {

struct ProjectionSettings {
  double tolerance = 1e-12;  // on ||Phi(q)||
  int max_iterations = 50;
};

// Minimum-norm Newton steps q <- q - Phi_q^+ Phi(q) until ||Phi|| <= tolerance.
// Returns the number of iterations; throws NumericalError when it does not
// converge or Phi_q loses rank.
int project_position(const Model& model, VecX& q, ClosureData& data,
                     const ProjectionSettings& settings = {});

// Orthogonal projection of v onto the null space of Phi_q(q).
void project_velocity(const Model& model, const VecX& q, VecX& v, ClosureData& data);

// ||Phi(q)|| and ||Phi_q(q) v|| (2-norms).
double position_residual(const Model& model, const VecX& q, ClosureData& data);
// ||(x, y) rows of Phi(q)||, m: how far the loops are open (angle rows left out).
double loop_position_residual(const Model& model, const VecX& q, ClosureData& data);
double velocity_residual(const Model& model, const VecX& q, const VecX& v, ClosureData& data);

}  // namespace kinoatlas

namespace kinoatlas {

// How far a user-given state may be from the manifold and still be moved
// onto it silently (the reference states have residuals of about 4e-9).
inline constexpr double kStateTolerance = 1e-6;

// Where a user-given state came from, for error messages.
struct StateOrigin {
  std::string file;  // file or "command line"
  int line = 0;
  std::string q_field, v_field;
};

// Checks a user-given state (sizes, finite values, loop closure, velocity
// constraint) and projects it onto the manifold. Beyond kStateTolerance it
// throws InputError naming the origin, unless `force_projection` is set.
void accept_state(const Model& model, VecX& q, VecX& v, const StateOrigin& origin,
                  bool force_projection = false);

}  // namespace kinoatlas
