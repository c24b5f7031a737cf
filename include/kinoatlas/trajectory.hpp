#pragma once
// A motion: samples of (t, q, v, u[, b]) and what produced it.
// On disk it is the JSON format kinoatlas.trajectory.v1 (docs/TRAJECTORY_FORMAT.md).

#include <kinoatlas/model.hpp>

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace kinoatlas {

struct Sample {
  double t = 0.0;
  VecX q, v;
  VecX u;                   // applied from this sample's t to the next one's
  std::optional<double> b;  // singularity-avoidance variable, when in use
};

struct Trajectory {
  bool success = true;
  std::string model;
  std::vector<std::string> coordinates;
  std::vector<std::string> actuated;
  std::vector<Sample> samples;
  // Further top-level fields (stats, junction, messages), written as given.
  nlohmann::json extra = nlohmann::json::object();
};

// An empty trajectory that names the model's coordinates.
Trajectory make_trajectory(const Model& model);

nlohmann::json to_json(const Trajectory& trajectory);
// Throws InputError (naming `source`) when the document is not a valid v1 trajectory.
Trajectory trajectory_from_json(const nlohmann::json& document, const std::string& source);

void write_trajectory_json(const Trajectory& trajectory, const std::string& path);
// Columns t, q..., v..., u..., and b when present.
void write_trajectory_csv(const Trajectory& trajectory, const std::string& path);
Trajectory read_trajectory_json(const std::string& path);

inline constexpr const char* kTrajectoryFormat = "kinoatlas.trajectory.v1";

}  // namespace kinoatlas
