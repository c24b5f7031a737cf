#pragma once
// One side of a gap closing's junction: a chain of the plan's segments
// re-simulated with fixed steps from a fixed state towards the junction,
// forward in time before it or backward in time after it. The gap closer
// (gap_closing.cpp) adjusts the sides' actions and durations until their
// ends meet.

#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/manifold/manifold.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>
#include <kinoatlas/planning/problem.hpp>
#include <kinoatlas/trajectory/trajectory.hpp>

#include <cstddef>
#include <utility>
#include <vector>

namespace kinoatlas::detail {

// A run of samples [first, last] under one action.
struct Segment {
  int first = 0, last = 0;
  VecX u;
  double duration = 0.0;
  int steps = 0;  // fixed step count of the re-simulation
};

// The actions of samples [begin, end): a new segment wherever u changes.
std::vector<Segment> segments_of(const Trajectory& t, int begin, int end);

// A sample's state as recorded (with its b).
VecX recorded_state(const StateManifold& manifold, const Sample& s);

// The chain from x0 under parameters p: the action of each segment scaled
// by the effort limits, then (with adjust_durations) its duration scaled by
// the planned one (bounded to 0.5x-1.5x).
class alignas(64) Side {  // aligned: the two sides run on two threads
 public:
  Side(const Problem& problem, const StateManifold& manifold, CollisionChecker& collisions,
       std::vector<Segment> segments, int direction, const VecX& x0, bool adjust_durations);

  int per_segment() const { return problem_.model.na() + (adjust_durations_ ? 1 : 0); }
  int size() const { return static_cast<int>(segments_.size()) * per_segment(); }
  const std::vector<Segment>& segments() const { return segments_; }

  VecX initial() const;  // the planned actions and durations
  double lower(int i) const { return is_duration(i) ? 0.5 : -1.0; }
  double upper(int i) const { return is_duration(i) ? 1.5 : 1.0; }

  // The state at the junction end of the chain under p, and in `violation`
  // by how much the motion leaves the limits and the clearance (slightly
  // tightened; zero when inside them); false when the dynamics fail. With
  // `record`, every state after x0 is appended with the time from x0
  // (signed) and the action of its step; with `step_error`, each segment's
  // largest step error (step_error_of) too. Afterwards clear() tells whether
  // every step kept the clearance (sweep_keeps_clearance).
  //
  // A finite-difference column changes one segment's parameters: the chain
  // resumes from the state at the first segment whose parameters differ
  // from the previous call's (kept at every segment's start), with the same
  // arithmetic as a run from x0, so the result is the same to the bit.
  bool simulate(const Eigen::Ref<const VecX>& p, VecX& x_end, double& violation,
                std::vector<std::pair<double, VecX>>* record = nullptr, std::vector<VecX>* actions = nullptr,
                std::vector<double>* step_error = nullptr);
  bool clear() const { return clear_; }

  // This side's copy takes `side`'s steps and its last motion (checkpoints
  // and end): it then simulates as `side` would, on another thread.
  void take_motion_of(const Side& side);

  // How many steps the chain takes from segment j's start to its end: the
  // cost of a finite-difference column of segment j's parameters.
  int steps_from(std::size_t j) const;
  int segment_of(int i) const { return i / per_segment(); }

  // Doubles segment j's step count (its steps were not accurate enough).
  void refine(std::size_t j);

 private:
  VecX action(const Eigen::Ref<const VecX>& p, std::size_t j) const {
    return p.segment(j * per_segment(), problem_.model.na()).cwiseProduct(limit_);
  }
  double duration(const Eigen::Ref<const VecX>& p, std::size_t j) const {
    return segments_[j].duration * (adjust_durations_ ? p[j * per_segment() + problem_.model.na()] : 1.0);
  }
  bool is_duration(int i) const { return adjust_durations_ && i % per_segment() == problem_.model.na(); }
  std::size_t first_change(const Eigen::Ref<const VecX>& p) const;
  double step_error_of(const VecX& q, const VecX& v, const VecX& u, double h);
  double excess(const VecX& q, const VecX& v, VecX& x);
  void probe(const VecX& q, const VecX& v);
  double sweep_excess(const VecX& q, const VecX& v, double h);

  // Projected RK4 with fixed steps: the end state is a smooth function of
  // the actions, as finite differences need (the atlas integrator's chart
  // switches would add jumps of the integration error's size).
  static constexpr double kStep = 0.008;
  static constexpr double kSafety = 1e-4;

  const Problem& problem_;
  const StateManifold& manifold_;
  CollisionChecker& collisions_;
  double distance_ = 0.0, speed_ = 0.0;
  bool clear_ = true;
  ProjectedRk4 rk4_;
  VecX q_whole_, v_whole_, q_halves_, v_halves_;  // step_error_of's
  std::vector<Segment> segments_;
  int direction_;
  VecX x0_;
  bool adjust_durations_;
  VecX limit_;
  double det_sign_ = 1.0;  // the sheet of X the side stays on
  // The previous call's motion: its parameters, the state at each segment's
  // start (the first valid_ of them), and its end when it ran to the end.
  struct Checkpoint {
    VecX q, v, x;
    double t, squared_excess;
    bool clear;
    double distance, speed;
  };
  std::vector<Checkpoint> checkpoints_;
  std::size_t valid_ = 0;
  VecX last_p_, last_end_;
  double last_violation_ = 0.0;
  bool last_ok_ = false;
};

// The motions of both sides at a solution: (signed time from the side's
// fixed end, state) per step, and the action of each step.
struct SideMotion {
  std::vector<std::pair<double, VecX>> states;
  std::vector<VecX> actions;
};

// Whether a side's motion from `from` keeps the limits at its states and
// between them (each step followed by its cubic Hermite interpolant, as
// the planner's integrator holds its steps; `check` holds both).
bool within_limits(const StateManifold& manifold, const VecX& from, const SideMotion& side);

}  // namespace kinoatlas::detail
