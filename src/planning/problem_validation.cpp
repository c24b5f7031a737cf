#include <kinoatlas/core/error.hpp>
#include <kinoatlas/model/constraint_projection.hpp>

#include "problem_validation.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

namespace kinoatlas::detail {

namespace {

// Checks against documented ranges, each failure one InputError.
class Checks {
 public:
  Checks(const Problem& problem, const FieldLines& lines) : problem_(problem), lines_(lines) {}

  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    const auto it = lines_.find(field);
    throw InputError(problem_.source, it == lines_.end() ? 0 : it->second, field, problem);
  }
  void in_range(double value, double lo, double hi, const std::string& field, bool open_lo = false) const {
    const bool ok = std::isfinite(value) && (open_lo ? value > lo : value >= lo) && value <= hi;
    if (!ok)
      fail(field, fmt::format("must be in {}{:g}, {:g}] (got {:g})", open_lo ? "(" : "[", lo, hi, value));
  }
  void int_range(long value, long lo, long hi, const std::string& field) const {
    if (value < lo || value > hi) fail(field, fmt::format("must be an integer in [{}, {}] (got {})", lo, hi, value));
  }
  void state(const VecX& q, const VecX& v, const std::string& which) const;

 private:
  const Problem& problem_;
  const FieldLines& lines_;
};

void Checks::state(const VecX& q, const VecX& v, const std::string& which) const {
  const Model& m = problem_.model;
  const std::string qf = which + ".q", vf = which + ".v";
  if (q.size() != m.nq()) fail(qf, fmt::format("expected {} positions, got {}", m.nq(), q.size()));
  if (v.size() != m.nq()) fail(vf, fmt::format("expected {} velocities, got {}", m.nq(), v.size()));
  if (!q.allFinite()) fail(qf, "positions must be finite numbers");
  if (!v.allFinite()) fail(vf, "velocities must be finite numbers");
  const auto line = lines_.find(qf);
  const StateOrigin origin{problem_.source, line == lines_.end() ? 0 : line->second, qf, vf};
  require_within_velocity_limits(m, v, origin);
  ClosureData closure(m);
  const double position_error = position_residual(m, q, closure);
  if (!(position_error <= kStateTolerance))
    fail(qf, fmt::format("the loops do not close at this state (residual {:.3g} > {:.0e})",
                         position_error, kStateTolerance));
  const double velocity_error = velocity_residual(m, q, v, closure);
  if (!(velocity_error <= kStateTolerance * std::max(1.0, v.norm())))
    fail(vf, fmt::format("velocities violate the loop constraints (|Phi_q v| = {:.3g})", velocity_error));
  require_outside_margin(m, q, problem_.avoidance, origin);
}

}  // namespace

void validate_problem(const Problem& p, const FieldLines& lines) {
  const Checks c(p, lines);
  c.in_range(p.goal_tolerance, 0.0, 1e3, "goal_tolerance", true);
  c.in_range(p.avoidance.margin, 1e-6, 1e3, "singularity_avoidance.margin");
  const PlannerSettings& s = p.planner;
  c.in_range(s.action_time, 0.0, 10.0, "planner.action_time", true);
  c.int_range(s.actions_per_extension, 0, 64, "planner.actions_per_extension");
  c.in_range(s.effort_reserve, 0.0, 0.99, "planner.effort_reserve");
  c.in_range(s.goal_bias, 0.0, 1.0, "planner.goal_bias");
  c.in_range(s.connect_bias, 0.0, 1.0, "planner.connect_bias");
  if (s.goal_bias + s.connect_bias > 1.0) c.fail("planner", "goal_bias + connect_bias must not exceed 1");
  if (s.integration.method == IntegrationMethod::ambient_rk4)
    c.fail("planner.integrator", "ambient-rk4 drifts off the manifold: rk4, trapezoid or projected-rk4");
  c.in_range(s.integration.step, 1e-5, 0.05, "planner.step");
  c.int_range(s.max_nodes, 2, 100000000, "planner.max_nodes");
  c.in_range(s.time_limit, 0.0, 1e6, "planner.time_limit", true);
  const AtlasSettings& a = p.atlas;
  c.in_range(a.chart_radius, 0.0, 1e3, "atlas.chart_radius", true);
  c.in_range(a.sampling_radius, 0.0, 1e3, "atlas.sampling_radius", true);
  c.in_range(a.chart_error, 0.0, 10.0, "atlas.chart_error", true);
  c.in_range(a.chart_angle, 0.0, std::numbers::pi / 2, "atlas.chart_angle", true);
  c.int_range(a.max_charts, 2, 100000000, "atlas.max_charts");
  c.state(p.start_q, p.start_v, "start");
  c.state(p.goal_q, p.goal_v, "goal");
}

}  // namespace kinoatlas::detail

namespace kinoatlas {

void validate_problem(const Problem& problem) { detail::validate_problem(problem, {}); }

}  // namespace kinoatlas
