#pragma once
/// @file
/// What a planner returns: one status, the plan, its statistics and the gap
/// closing's record; and how a caller watches and stops a planner.

#include <kinoatlas/planning/gap_closing.hpp>
#include <kinoatlas/trajectory/trajectory.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

namespace kinoatlas {

/// atlas-rrt is the paper's planner (planner.hpp); ompl-kpiece, ompl-sst and
/// ompl-rrt are OMPL's control planners on the same manifold, integrator,
/// limits and goal; the -ambient kinds are the same planners with the
/// propagator a user would write without an atlas (fixed-step RK4 on (q, v)
/// projected back onto the loop closure, the margin an invalid state): the
/// baseline of docs/RESULTS.md.
enum class PlannerKind {
  atlas_rrt,
  ompl_kpiece,
  ompl_sst,
  ompl_rrt,
  ompl_kpiece_ambient,
  ompl_sst_ambient,
  ompl_rrt_ambient
};

const char* to_string(PlannerKind kind);  ///< "atlas-rrt", "ompl-kpiece", ..., "ompl-rrt-ambient"
bool parse_planner_kind(const std::string& name, PlannerKind& kind);
/// Every kind's name, comma-separated, for messages and help texts.
std::string planner_kind_names();
/// Whether the kind propagates in ambient coordinates (the -ambient kinds).
bool ambient_propagation(PlannerKind kind);
/// Whether this build of the library has the planner (OMPL's are optional);
/// the require_ form throws InputError (field "planner") when it has not.
bool planner_available(PlannerKind kind);
void require_planner_available(PlannerKind kind);

/// The search's cost when the trees had grown to `nodes` (both together).
struct GrowthPoint {
  int nodes = 0;
  long iterations = 0;
  double time_s = 0.0;          ///< wall, from the start of the search
  double nearest_time_s = 0.0;  ///< of it, in nearest-neighbour queries
  double heap_bytes = 0.0;      ///< heap in use beyond what it was at the start
};

struct PlannerStats {
  double planning_time_s = 0.0;  ///< wall, search and gap closing
  double cpu_time_s = 0.0;       ///< the planning thread's, and a paired search's helper's (spinning included)
  int nodes = 0, start_tree_nodes = 0, goal_tree_nodes = 0;
  int charts = 0;
  long iterations = 0;
  /// The goal tree's extensions; the start tree's are the iterations. One
  /// thread skips the goal tree's turn while its extensions add nodes less
  /// than half as often as the start tree's (docs/PLANNER.md).
  long goal_tree_extensions = 0;
  std::uint64_t seed = 0;
  int threads = 1;                ///< searches run in parallel (planner.threads)
  std::uint64_t search_seed = 0;  ///< seed of the search whose result this is (= seed with one thread)
  double best_gap = 0.0;          ///< closest the trees (or the tree and the goal) came, metric units
  /// Candidate motions not added as repeats of a sibling's: an action a
  /// child of the node already ran (not simulated again), or a motion that
  /// ends where a sibling's does.
  long repeated_motions = 0;
  double nearest_time_s = 0.0;  ///< wall time in nearest-neighbour queries
  /// Heap in use at the end of the search beyond what it was at its start
  /// (the trees, the atlas and their indices; they only grow, so this is the
  /// peak). Process-wide: meaningful when one plan runs at a time.
  double heap_bytes = 0.0;
  /// Recorded as the trees pass 1000, 2000, 5000, 10000, ... nodes.
  std::vector<GrowthPoint> growth;
};

enum class PlanStatus {
  solved,
  limit_reached,       ///< time, node or chart limit before the trees met
  no_solution_exists,  ///< e.g. start and goal on different sheets of X
  cancelled            // stopped from outside (PlanControl)
};
const char* to_string(PlanStatus status);  ///< "solved", "limit reached", ...

struct PlanResult {
  PlanStatus status = PlanStatus::limit_reached;
  std::string message;  ///< why it is not solved ("" when solved)
  PlannerKind planner = PlannerKind::atlas_rrt;
  bool singularity_avoidance = true;
  Trajectory trajectory;  ///< the plan; no samples unless solved
  PlannerStats stats;
  std::optional<double> goal_error;             ///< metric, last sample to the goal (solved)
  std::optional<GapClosingResult> gap_closing;  ///< when the gap closer ran

  bool solved() const { return status == PlanStatus::solved; }
};

/// The message of a plan stopped from outside (PlanStatus::cancelled).
inline constexpr const char* kCancelledMessage = "stopped from outside before a plan was found";

/// A result without a plan (the one place failures are built): the model's
/// empty trajectory, the status and the message.
PlanResult unsolved_result(const Model& model, PlanStatus status, std::string message, PlannerKind planner,
                           bool singularity_avoidance, std::uint64_t seed);

/// How a caller watches and stops a plan.
struct PlanControl {
  /// Called about every `progress_interval` seconds while searching;
  /// returning false stops the plan (status cancelled).
  std::function<bool(const PlannerStats&)> progress;
  double progress_interval = 0.5;
  /// A stop request ends the plan as cancelled (as the time limit does, as
  /// limit_reached).
  std::stop_token stop;
};

}  // namespace kinoatlas
