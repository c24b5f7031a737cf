#pragma once
/// @file
/// Trajectory files, format kinoatlas.trajectory.v1 (docs/TRAJECTORY_FORMAT.md):
/// the one place where plans, simulations and executions become JSON and
/// where files become trajectories again. Every writer puts the motion
/// (samples, names, junction) and the top-level keys of what produced it;
/// outputs are written atomically (core/output_file.hpp).

#include <kinoatlas/execution/tracking.hpp>
#include <kinoatlas/optimization/optimize.hpp>
#include <kinoatlas/planning/plan_result.hpp>
#include <kinoatlas/trajectory/simulate.hpp>

#include <functional>
#include <optional>
#include <string>

namespace kinoatlas {

inline constexpr const char* kTrajectoryFormat = "kinoatlas.trajectory.v1";

/// What a trajectory file may hold: times in [0, kMaxTrajectoryTime] s, every
/// position, rate, action and b within +-kMaxTrajectoryValue, so that every
/// figure drawn or checked from it is finite.
inline constexpr double kMaxTrajectoryTime = 1e6;
inline constexpr double kMaxTrajectoryValue = 1e6;

/// A trajectory file as read back: the motion, whether its producer reached
/// its end, why not, and a plan's statistics.
struct TrajectoryFile {
  Trajectory trajectory;
  bool success = true;
  std::string message;
  std::optional<PlannerStats> stats;
};

/// The document of each producer, as text (JSON, one space indent).
std::string plan_json(const PlanResult& result);
std::string simulation_json(const SimulationResult& result);
std::string tracking_json(const TrackingResult& result);
/// An optimized motion as a plan file, with the optimization's figures under "optimization".
std::string optimization_json(const OptimizeResult& result);

void write_plan(const PlanResult& result, const std::string& path);
void write_simulation(const SimulationResult& result, const std::string& path);
void write_tracking(const TrackingResult& result, const std::string& path);
void write_optimization(const OptimizeResult& result, const std::string& path);
/// Columns t, q..., v..., u..., and b when present.
std::string trajectory_csv(const Trajectory& trajectory);
void write_trajectory_csv(const Trajectory& trajectory, const std::string& path);

/// Throws InputError naming the file (and the field) when it cannot be read
/// or is not a valid v1 trajectory. Time and memory are linear in the
/// file's size (the samples are read as the parser reaches them). `poll`,
/// when given, is called every thousand samples: whatever it throws ends
/// the read (Python's Ctrl-C does).
TrajectoryFile read_trajectory_file(const std::string& path, const std::function<void()>& poll = {});
TrajectoryFile parse_trajectory_file(const std::string& json_text, const std::string& name,
                                     const std::function<void()>& poll = {});

}  // namespace kinoatlas
