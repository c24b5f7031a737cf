#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/model/constraint_projection.hpp>

#include "problem_validation.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <string_view>
#include <unordered_set>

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
    if (!ok) fail(field, fmt::format("must be in {}{:g}, {:g}] (got {:g})", open_lo ? "(" : "[", lo, hi, value));
  }
  void int_range(long value, long lo, long hi, const std::string& field) const {
    if (value < lo || value > hi) fail(field, fmt::format("must be an integer in [{}, {}] (got {})", lo, hi, value));
  }
  void state(const VecX& q, const VecX& v, const std::string& which) const;
  void work_cell() const;
  void clear_of_obstacles(CollisionChecker& checker, const VecX& q, const std::string& which) const;

 private:
  const Problem& problem_;
  const FieldLines& lines_;
};

void Checks::state(const VecX& q, const VecX& v, const std::string& which) const {
  const Model& m = problem_.model;
  // A state the file gives in task space is named by its end_effector field.
  const bool task_space = lines_.count(which + ".end_effector") > 0;
  const std::string qf = task_space ? which + ".end_effector" : which + ".q", vf = task_space ? qf : which + ".v";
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
    fail(qf, fmt::format("the loops do not close at this state (residual {:.3g} > {:.0e})", position_error,
                         kStateTolerance));
  const double velocity_error = velocity_residual(m, q, v, closure);
  if (!(velocity_error <= kStateTolerance * std::max(1.0, v.norm())))
    fail(vf, fmt::format("velocities violate the loop constraints (|Phi_q v| = {:.3g})", velocity_error));
  require_outside_margin(m, q, problem_.avoidance, origin);
}

// Obstacles with names of their own and solid shapes; pairs that can be checked.
void Checks::work_cell() const {
  const Problem& p = problem_;
  in_range(p.collisions.clearance, 0.0, kMaxClearance, "collisions.clearance");
  if (p.obstacles.size() > kMaxObstacles)
    fail("obstacles",
         fmt::format("{} obstacles, more than the {} a work cell may have", p.obstacles.size(), kMaxObstacles));
  std::unordered_set<std::string_view> names;
  for (std::size_t i = 0; i < p.obstacles.size(); ++i) {
    const std::string f = fmt::format("obstacles[{}]", i);
    const std::string& name = p.obstacles[i].name;
    if (name.empty()) fail(f + ".name", "must not be empty");
    if (p.model.link_index(name) >= 0) fail(f + ".name", fmt::format("'{}' is the name of a link", name));
    if (!names.insert(name).second) fail(f + ".name", fmt::format("duplicate obstacle name '{}'", name));
    if (const std::string why = shape_problem(p.obstacles[i].shape); !why.empty()) fail(f, why);
  }
  auto pairs = [&](const std::vector<NamePair>& list, const std::string& field, bool checked) {
    for (std::size_t i = 0; i < list.size(); ++i)
      if (const std::string why = pair_problem(p.model, p.obstacles, list[i], checked); !why.empty())
        fail(fmt::format("{}[{}]", field, i), why);
  };
  if (p.collisions.check) pairs(*p.collisions.check, "collisions.check", true);
  pairs(p.collisions.ignore, "collisions.ignore", false);
}

// A start or goal closer to an obstacle than the clearance can only be left
// through a collision: said at once, with the pair.
void Checks::clear_of_obstacles(CollisionChecker& checker, const VecX& q, const std::string& which) const {
  const Clearance c = checker.distance(q);
  if (c.distance < checker.clearance())
    fail(which + ".q", fmt::format("in collision: {} are {:.4g} m apart, less than the clearance {:g} m",
                                   checker.pair_label(c.pair), c.distance, checker.clearance()));
}

}  // namespace

void validate_problem(const Problem& p, const FieldLines& lines) {
  const Checks c(p, lines);
  c.in_range(p.goal_tolerance, 0.0, 1e3, "goal_tolerance", true);
  c.in_range(p.avoidance.margin, 1e-6, 1e3, "singularity_avoidance.margin");
  const PlannerSettings& s = p.planner;
  c.in_range(s.action_time, 0.0, 10.0, "planner.action_time", true);
  c.int_range(s.actions_per_extension, 0, 64, "planner.actions_per_extension");
  c.int_range(s.simulated_actions, 0, 64, "planner.simulated_actions");
  c.in_range(s.effort_reserve, 0.0, 0.99, "planner.effort_reserve");
  c.in_range(s.goal_bias, 0.0, 1.0, "planner.goal_bias");
  c.in_range(s.connect_bias, 0.0, 1.0, "planner.connect_bias");
  if (s.goal_bias + s.connect_bias > 1.0) c.fail("planner", "goal_bias + connect_bias must not exceed 1");
  if (s.integration.method == IntegrationMethod::ambient_rk4)
    c.fail("planner.integrator", "ambient-rk4 drifts off the manifold: rk4, trapezoid or projected-rk4");
  c.in_range(s.integration.step, 1e-5, 0.05, "planner.step");
  c.int_range(s.max_nodes, 2, 100000000, "planner.max_nodes");
  c.int_range(s.threads, 1, kMaxPlannerThreads, "planner.threads");
  const GapClosingSettings& g = s.gap_closing;  // set in code only
  if (g.segments.empty()) c.fail("planner.gap_closing.segments", "must list at least one count");
  for (int n : g.segments) c.int_range(n, 1, 1000, "planner.gap_closing.segments");
  c.int_range(g.max_iterations, 0, 10000, "planner.gap_closing.max_iterations");
  c.in_range(g.tolerance, 0.0, 1.0, "planner.gap_closing.tolerance");
  c.in_range(g.accept, 0.0, 1.0, "planner.gap_closing.accept", true);
  c.in_range(s.time_limit, 0.0, 1e6, "planner.time_limit", true);
  const AtlasSettings& a = p.atlas;
  c.in_range(a.chart_radius, 0.0, 1e3, "atlas.chart_radius", true);
  c.in_range(a.sampling_radius, 0.0, 1e3, "atlas.sampling_radius", true);
  c.in_range(a.chart_error, 0.0, 10.0, "atlas.chart_error", true);
  c.in_range(a.chart_angle, 0.0, std::numbers::pi / 2, "atlas.chart_angle", true);
  c.int_range(a.max_charts, 2, 100000000, "atlas.max_charts");
  if (p.model.nq() > kMaxPlanningJoints)
    c.fail("model", fmt::format("{} joint coordinates, more than the {} a planned model may have (each extension "
                                "costs O(n^3): docs/PROBLEM_FORMAT.md)",
                                p.model.nq(), kMaxPlanningJoints));
  for (const Link& link : p.model.links)
    if (link.shapes.size() > static_cast<std::size_t>(kMaxLinkShapes))
      c.fail("model", fmt::format("link '{}' has {} shapes, more than the {} a link may have", link.name,
                                  link.shapes.size(), kMaxLinkShapes));
  c.work_cell();
  c.state(p.start_q, p.start_v, "start");
  c.state(p.goal_q, p.goal_v, "goal");
  CollisionChecker checker(p.model, p.obstacles, p.collisions);
  c.clear_of_obstacles(checker, p.start_q, "start");
  c.clear_of_obstacles(checker, p.goal_q, "goal");
}

}  // namespace kinoatlas::detail

namespace kinoatlas {

void validate_problem(const Problem& problem) { detail::validate_problem(problem, {}); }

}  // namespace kinoatlas
