#include <kinoatlas/core/error.hpp>
#include <kinoatlas/model/constraint_projection.hpp>
#include <kinoatlas/model/state_input.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace kinoatlas {

namespace {

// rad or m. Beyond it the loops' round-off approaches the projection's
// tolerance (1e-12): the throw plans and checks with an angle wound up 300
// turns (1,885 rad), but a plan at 1,000 turns fails `check`'s
// re-simulation and at 3,000 turns the start's projection fails.
constexpr double kMaxPosition = 1000.0;

}  // namespace

void require_within_velocity_limits(const Model& model, const VecX& v, const StateOrigin& origin) {
  for (int i = 0; i < model.nq(); ++i)
    if (std::abs(v[i]) > model.joints[i].velocity_limit)
      throw InputError(origin.file, origin.line, origin.v_field,
                       fmt::format("rate of {} is {} but its limit is {}", model.joints[i].name, v[i],
                                   model.joints[i].velocity_limit));
}

void accept_state(const Model& model, VecX& q, VecX& v, const StateOrigin& origin, bool force_projection) {
  auto fail = [&](const std::string& field, const std::string& problem) {
    throw InputError(origin.file, origin.line, field, problem);
  };
  if (q.size() != model.nq())
    fail(origin.q_field,
         fmt::format("expected {} positions (one per joint of '{}'), got {}", model.nq(), model.name, q.size()));
  if (v.size() != model.nq())
    fail(origin.v_field,
         fmt::format("expected {} velocities (one per joint of '{}'), got {}", model.nq(), model.name, v.size()));
  for (int i = 0; i < q.size(); ++i)
    if (!(std::abs(q[i]) <= kMaxPosition))  // also NaN
      fail(origin.q_field, fmt::format("positions must be finite, within +-{:g} (got {:.6g} for {}); wind "
                                       "angles back by whole turns",
                                       kMaxPosition, q[i], model.joints[i].name));
  if (!(v.array().abs() <= 1e6).all()) fail(origin.v_field, "velocities must be finite, within +-1e6");
  require_within_velocity_limits(model, v, origin);
  ClosureData data(model);
  const double position_error = position_residual(model, q, data);
  if (position_error > kStateTolerance && !force_projection)
    fail(origin.q_field, fmt::format("the loops do not close at this state (residual {:.3g} > "
                                     "{:.0e})",
                                     position_error, kStateTolerance));
  // A degenerate model (coinciding joints) or state loses the rank of Phi_q:
  // the state's fault, reported as such.
  try {
    project_position(model, q, data);
  } catch (const NumericalError& e) {
    fail(origin.q_field, e.what());
  }
  const double velocity_error = velocity_residual(model, q, v, data);
  if (velocity_error > kStateTolerance * std::max(1.0, v.norm()) && !force_projection)
    fail(origin.v_field, fmt::format("velocities violate the loop constraints (|Phi_q v| = {:.3g})", velocity_error));
  try {
    project_velocity(model, q, v, data);
  } catch (const NumericalError& e) {
    fail(origin.v_field, e.what());
  }
}

}  // namespace kinoatlas
