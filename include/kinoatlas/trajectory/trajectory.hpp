#pragma once
/// @file
/// A motion of one model: samples of (t, q, v, u[, b]), and where the two
/// halves of a bidirectional plan meet. Plain data; files are read and
/// written by io/trajectory_file.hpp (format kinoatlas.trajectory.v1).

#include <kinoatlas/model/model.hpp>

#include <optional>
#include <string>
#include <vector>

namespace kinoatlas {

class StateManifold;

struct Sample {
  double t = 0.0;
  VecX q, v;
  VecX u;                   ///< applied from this sample's t to the next one's
  std::optional<double> b;  ///< singularity-avoidance variable, when in use
};

/// Where the start tree's branch ends and the goal tree's begins:
/// samples[index] and samples[index + 1] have the same time, and the states
/// differ by `gap` (0 to the gap closer's tolerance once it is closed).
struct Junction {
  int index = 0;
  double gap = 0.0;                  ///< metric (metric.hpp)
  std::optional<double> gap_before;  ///< the raw plan's gap, when the gap was closed
};

struct Trajectory {
  std::string source;  ///< file it was read from ("" when made in code)
  std::string model;
  std::vector<std::string> coordinates;
  std::vector<std::string> actuated;
  std::vector<Sample> samples;
  std::optional<Junction> junction;

  /// Time from the first sample to the last, s (0 without samples).
  double duration() const { return samples.empty() ? 0.0 : samples.back().t - samples.front().t; }
};

/// The name errors about a trajectory give: its file, or "trajectory".
inline std::string source_name(const Trajectory& t) { return t.source.empty() ? "trajectory" : t.source; }

/// An empty trajectory that names the model's coordinates.
Trajectory make_trajectory(const Model& model);

/// Throws InputError naming the trajectory's file when it is not one of
/// `model` (name, coordinates, actuators) or has no samples.
void require_trajectory_of(const Model& model, const Trajectory& trajectory);

/// A sample of state x = (q, v[, b]) at time t with action u (b when in use).
Sample make_sample(const StateManifold& manifold, double t, const VecX& x, const VecX& u);

}  // namespace kinoatlas
