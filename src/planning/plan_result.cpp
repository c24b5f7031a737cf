#include <kinoatlas/core/error.hpp>
#include <kinoatlas/planning/planner.hpp>

namespace kinoatlas {

const char* to_string(PlannerKind kind) {
  switch (kind) {
    case PlannerKind::atlas_rrt:
      return "atlas-rrt";
    case PlannerKind::ompl_kpiece:
      return "ompl-kpiece";
    case PlannerKind::ompl_sst:
      return "ompl-sst";
    case PlannerKind::ompl_rrt:
      return "ompl-rrt";
    case PlannerKind::ompl_kpiece_ambient:
      return "ompl-kpiece-ambient";
    case PlannerKind::ompl_sst_ambient:
      return "ompl-sst-ambient";
    case PlannerKind::ompl_rrt_ambient:
      return "ompl-rrt-ambient";
  }
  return "?";
}

namespace {
constexpr PlannerKind kPlannerKinds[] = {
    PlannerKind::atlas_rrt,       PlannerKind::ompl_kpiece,         PlannerKind::ompl_sst,
    PlannerKind::ompl_rrt,        PlannerKind::ompl_kpiece_ambient, PlannerKind::ompl_sst_ambient,
    PlannerKind::ompl_rrt_ambient};
}  // namespace

bool parse_planner_kind(const std::string& name, PlannerKind& kind) {
  for (PlannerKind k : kPlannerKinds)
    if (name == to_string(k)) {
      kind = k;
      return true;
    }
  return false;
}

std::string planner_kind_names() {
  std::string names;
  for (PlannerKind k : kPlannerKinds) names += (names.empty() ? "" : ", ") + std::string(to_string(k));
  return names;
}

bool ambient_propagation(PlannerKind kind) {
  return kind == PlannerKind::ompl_kpiece_ambient || kind == PlannerKind::ompl_sst_ambient ||
         kind == PlannerKind::ompl_rrt_ambient;
}

bool planner_available(PlannerKind kind) {
#ifdef KINOATLAS_WITH_OMPL
  (void)kind;
  return true;
#else
  return kind == PlannerKind::atlas_rrt;
#endif
}

void require_planner_available(PlannerKind kind) {
  if (!planner_available(kind))
    throw InputError("", 0, "planner",
                     std::string(to_string(kind)) + " is not built in (this kinoatlas was built without OMPL)");
}

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::solved:
      return "solved";
    case PlanStatus::limit_reached:
      return "limit reached";
    case PlanStatus::no_solution_exists:
      return "no solution exists";
    case PlanStatus::cancelled:
      return "cancelled";
  }
  return "?";
}

PlanResult unsolved_result(const Model& model, PlanStatus status, std::string message, PlannerKind planner,
                           bool singularity_avoidance, std::uint64_t seed) {
  PlanResult result;
  result.status = status;
  result.message = std::move(message);
  result.planner = planner;
  result.singularity_avoidance = singularity_avoidance;
  result.trajectory = make_trajectory(model);
  result.stats.seed = result.stats.search_seed = seed;
  return result;
}

}  // namespace kinoatlas
