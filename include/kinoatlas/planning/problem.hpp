#pragma once
/// @file
/// A planning problem: a mechanism, its work cell (obstacles, checked pairs,
/// clearance), start and goal states, the goal tolerance, singularity
/// avoidance and the planner's settings.
/// Read from YAML (problem_io.hpp, docs/PROBLEM_FORMAT.md) or built in code;
/// every field has a documented default and range except the model and the
/// two states, and validate_problem checks a problem however it was made.

#include <kinoatlas/collision/work_cell.hpp>
#include <kinoatlas/manifold/atlas.hpp>
#include <kinoatlas/manifold/integrator.hpp>
#include <kinoatlas/manifold/manifold.hpp>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace kinoatlas {

/// How an extension chooses its candidate actions.
enum class Steering {
  linearised,  ///< towards the target over halving horizons (steering.hpp)
  random       // uniformly within the effort limits, as the reference
};

/// How the planner closes the junction of a bidirectional plan
/// (gap_closing.hpp).
struct GapClosingSettings {
  /// How many actions around the junction are adjusted (half before it, half
  /// after): tried in turn until one count closes the gap. Most throws close
  /// with 4 or 8; {4, 16} took 1.3x the time closing 40 raw throws and
  /// closed one fewer.
  std::vector<int> segments = {4, 8, 12, 16};
  int max_iterations = 200;      ///< Gauss-Newton steps per attempt
  double tolerance = 1e-9;       ///< metric: the iteration stops below it
  double accept = 1e-6;          ///< metric: a gap at most this is closed
  bool adjust_durations = true;  ///< also move each action's duration (within 0.5x-1.5x)
};

/// The most threads one plan may use (planner.threads).
inline constexpr int kMaxPlannerThreads = 64;
/// The most joint coordinates (nq) a planned model may have: every
/// extension linearises the dynamics and solves a box-constrained quadratic
/// in the actions, O(nq^3); a chain of 200 joints took about 4 s an
/// extension, so that no budget would plan it (validate_problem, "model").
inline constexpr int kMaxPlanningJoints = 128;

/// What the optimization stage after a plan minimises (planner.optimize;
/// optimization/optimize.hpp, docs/OPTIMIZE.md).
enum class Objective {
  time,   ///< the least duration
  effort  // the least integral of |u|^2 over a given duration
};
const char* to_string(Objective objective);  ///< "time", "effort"
bool parse_objective(const std::string& name, Objective& objective);

struct PlannerSettings {
  bool bidirectional = true;
  bool close_gap = true;  ///< refine the plan where the trees met (gap_closing.hpp)
  GapClosingSettings gap_closing;
  double action_time = 0.1;       ///< s, each action is held for up to this long
  int actions_per_extension = 0;  ///< candidate actions per extension, 1-64; 0 means 2 n_a
  /// How many of them are simulated with linearised steering, 0-64, 0
  /// meaning all: those whose predicted distance to the target is smallest
  /// (a candidate whose dynamics were singular at the node has no prediction
  /// and comes last). With random steering all are simulated.
  int simulated_actions = 1;
  /// An extension whose motion comes no closer to its target still adds the
  /// state at its action's end (classic kinodynamic RRT); false adds only
  /// motions that come closer (docs/PLANNER.md).
  bool always_extend = true;
  Steering steering = Steering::linearised;
  /// Share of every effort limit the plan leaves unused, for feedback when it
  /// is executed on a robot that differs from the model (docs/EXECUTION.md).
  double effort_reserve = 0.0;
  double goal_bias = 0.05;    ///< probability of steering a tree to the other's root
  double connect_bias = 0.2;  ///< probability of steering to the other tree's newest node
  IntegratorSettings integration;
  int max_nodes = 2000000;    ///< both trees together (per search)
  double time_limit = 600.0;  ///< s of wall time
  std::uint64_t seed = 1;
  /// Threads for one plan, 1 to kMaxPlannerThreads. With two trees, two
  /// grow them at once, each tree with its own atlas; more run several such
  /// searches (search_count), each with its own seed (search_seed), and the
  /// plan is that of the one that meets in the fewest iterations. The plan
  /// depends on the seed and the thread count only (docs/PLANNER.md,
  /// "Threads").
  int threads = 1;
  /// When set, `plan` (the command) and plan_and_optimize optimize the plan
  /// in this objective within the same time_limit (docs/OPTIMIZE.md).
  std::optional<Objective> optimize;

  int candidates(const Model& model) const {
    return actions_per_extension > 0 ? actions_per_extension : 2 * model.na();
  }
  int simulated(const Model& model) const {
    const bool ranked = steering == Steering::linearised && simulated_actions > 0;
    return ranked ? std::min(simulated_actions, candidates(model)) : candidates(model);
  }
};

struct Problem {
  std::string source;  ///< the problem file ("" when built in code)
  Model model;
  VecX start_q, start_v, goal_q, goal_v;  ///< on the manifold after loading
  double goal_tolerance = 0.1;            ///< in the planner metric (metric.hpp)
  std::vector<Obstacle> obstacles;        ///< docs/COLLISIONS.md
  CollisionSettings collisions;
  SingularityAvoidance avoidance;
  AtlasSettings atlas;
  PlannerSettings planner;
};

/// Checks every field against its documented range (docs/PROBLEM_FORMAT.md)
/// and the states against the model (sizes, finite, on the manifold within
/// kStateTolerance, within the velocity limits, outside the singularity
/// margin, every checked pair at least the clearance apart). Throws InputError naming problem.source and the field as
/// in the file ("planner.step", "start.q", ...). The loader calls it too, so a problem built in code meets the same
/// checks as one read from a file.
void validate_problem(const Problem& problem);

/// The seed of search `index` (0 to threads - 1) of a plan with `seed`: the
/// seed itself for search 0 (so one thread is the plain search), a SplitMix64
/// mix of both for the others, in [0, 2^63).
std::uint64_t search_seed(std::uint64_t seed, int index);

/// The problem the planners search: each actuator's effort limit reduced by
/// planner.effort_reserve. Their plans are checked against the full limits.
Problem planning_problem(const Problem& problem);

}  // namespace kinoatlas
