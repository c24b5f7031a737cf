#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/planning/gap_closing.hpp>
#include <kinoatlas/manifold/integrator.hpp>
#include <kinoatlas/manifold/metric.hpp>
#include <kinoatlas/manifold/manifold.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>

#include "core/fork_join.hpp"
#include "planning/box_least_squares.hpp"
#include "planning/parallel_gap_closing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

namespace kinoatlas {

namespace {

using detail::ForkJoin;

// A run of samples [first, last] under one action.
struct Segment {
  int first = 0, last = 0;
  VecX u;
  double duration = 0.0;
  int steps = 0;  // fixed step count of the re-simulation
};

// The actions of samples [begin, end): a new segment wherever u changes.
std::vector<Segment> segments_of(const Trajectory& t, int begin, int end) {
  std::vector<Segment> segments;
  for (int i = begin; i < end; ++i) {
    if (segments.empty() || !(t.samples[i].u == segments.back().u)) segments.push_back({i, i, t.samples[i].u, 0.0, 0});
    Segment& s = segments.back();
    s.last = i + 1;
    s.duration = t.samples[i + 1].t - t.samples[s.first].t;
  }
  return segments;
}

// Weight of the limit excess against the gap in the residual.
constexpr double kViolationWeight = 10.0;

// One side of the junction: a chain of segments simulated from a fixed
// state towards the junction, forward in time before it (direction +1) or
// backward in time after it (-1). Parameters are scaled: forces by their
// limits, durations by their original values (bounded to 0.5x-1.5x).
class alignas(64) Side {  // aligned: the two sides run on two threads
 public:
  Side(const Problem& problem, const StateManifold& manifold, CollisionChecker& collisions,
       std::vector<Segment> segments, int direction, const VecX& x0, bool adjust_durations)
      : problem_(problem),
        manifold_(manifold),
        collisions_(collisions),
        rk4_(problem.model),
        q_whole_(problem.model.nq()),
        v_whole_(problem.model.nq()),
        q_halves_(problem.model.nq()),
        v_halves_(problem.model.nq()),
        segments_(std::move(segments)),
        direction_(direction),
        x0_(x0),
        adjust_durations_(adjust_durations) {
    const Model& m = problem.model;
    if (manifold.has_b()) det_sign_ = singularity_function(m, manifold.q(x0), rk4_.dynamics) > 0.0 ? 1.0 : -1.0;
    limit_ = effort_limits(m);
    // As many steps as the planner's integrator took (it met local_error
    // with them), and no step longer than kStep; the check at the solution
    // (refine) adds steps where that was not enough. Twice the planner's
    // steps at 4 ms cost 1.5x the time for as many closings (throw, seeds
    // 1-40).
    for (Segment& s : segments_) s.steps = std::max(s.last - s.first, static_cast<int>(std::ceil(s.duration / kStep)));
    const int nq = m.nq();
    checkpoints_.assign(segments_.size(), {VecX(nq), VecX(nq), VecX(x0.size()), 0.0, 0.0, true, 0.0, 0.0});
    last_p_ = VecX::Constant(size(), std::numeric_limits<double>::quiet_NaN());  // nothing simulated yet
    last_end_ = x0;
  }

  int per_segment() const { return problem_.model.na() + (adjust_durations_ ? 1 : 0); }
  int size() const { return static_cast<int>(segments_.size()) * per_segment(); }
  const std::vector<Segment>& segments() const { return segments_; }

  VecX initial() const {
    VecX p(size());
    for (std::size_t j = 0; j < segments_.size(); ++j) {
      p.segment(j * per_segment(), problem_.model.na()) = segments_[j].u.cwiseQuotient(limit_);
      if (adjust_durations_) p[j * per_segment() + problem_.model.na()] = 1.0;
    }
    return p;
  }
  double lower(int i) const { return is_duration(i) ? 0.5 : -1.0; }
  double upper(int i) const { return is_duration(i) ? 1.5 : 1.0; }

  VecX action(const Eigen::Ref<const VecX>& p, std::size_t j) const {
    return p.segment(j * per_segment(), problem_.model.na()).cwiseProduct(limit_);
  }
  double duration(const Eigen::Ref<const VecX>& p, std::size_t j) const {
    return segments_[j].duration * (adjust_durations_ ? p[j * per_segment() + problem_.model.na()] : 1.0);
  }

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
                std::vector<double>* step_error = nullptr) {
    const std::size_t n = segments_.size();
    std::size_t j = 0;  // the segment to start from
    if (step_error) step_error->assign(n, 0.0);
    if (!record && !actions && !step_error) {
      const std::size_t changed = first_change(p);
      if (changed == n && last_ok_) {  // the previous call's motion
        x_end = last_end_;
        violation = last_violation_;
        return true;
      }
      if (valid_ > 0) j = std::min(changed, valid_ - 1);
    }
    VecX q, v;
    double t = 0.0, squared_excess = 0.0;
    if (j == 0) {
      q = manifold_.q(x0_);
      v = manifold_.v(x0_);
      x_end = x0_;
      clear_ = true;
      if (collisions_.active()) probe(q, v);
    } else {
      const Checkpoint& c = checkpoints_[j];
      q = c.q, v = c.v, x_end = c.x, t = c.t, squared_excess = c.squared_excess;
      clear_ = c.clear, distance_ = c.distance, speed_ = c.speed;
    }
    last_p_ = p;
    last_ok_ = false;
    for (; j < n; ++j) {
      Checkpoint& c = checkpoints_[j];
      c.q = q, c.v = v, c.x = x_end, c.t = t, c.squared_excess = squared_excess;
      c.clear = clear_, c.distance = distance_, c.speed = speed_;
      valid_ = j + 1;  // checkpoints 0..j hold this p's motion
      const VecX u = action(p, j);
      const double h = direction_ * duration(p, j) / segments_[j].steps;
      for (int s = 0; s < segments_[j].steps; ++s) {
        try {
          if (step_error) {  // the same step, also taken in two halves
            (*step_error)[j] = std::max((*step_error)[j], step_error_of(q, v, u, h));
            q = q_whole_, v = v_whole_;
          } else {
            rk4_.step(problem_.model, q, v, u, h);
          }
        } catch (const NumericalError&) {
          return false;
        }
        t += h;
        squared_excess += excess(q, v, x_end) + sweep_excess(q, v, h);
        if (!x_end.allFinite()) return false;
        if (record) record->emplace_back(t, x_end);
        if (actions) actions->push_back(u);
      }
    }
    violation = std::sqrt(squared_excess);
    last_ok_ = true;
    last_end_ = x_end;
    last_violation_ = violation;
    return true;
  }
  bool clear() const { return clear_; }

  // This side's copy takes `side`'s steps and its last motion (checkpoints
  // and end): it then simulates as `side` would, on another thread.
  void take_motion_of(const Side& side) {
    segments_ = side.segments_;
    checkpoints_ = side.checkpoints_;
    valid_ = side.valid_;
    last_p_ = side.last_p_, last_end_ = side.last_end_;
    last_violation_ = side.last_violation_;
    last_ok_ = side.last_ok_;
  }

  // How many steps the chain takes from segment j's start to its end: the
  // cost of a finite-difference column of segment j's parameters.
  int steps_from(std::size_t j) const {
    int steps = 0;
    for (std::size_t k = j; k < segments_.size(); ++k) steps += segments_[k].steps;
    return steps;
  }
  int segment_of(int i) const { return i / per_segment(); }

  // Doubles segment j's step count (its steps were not accurate enough).
  void refine(std::size_t j) {
    segments_[j].steps *= 2;
    valid_ = 0;
    last_ok_ = false;
  }

 private:
  // The error of one step of h from (q, v) by step doubling: the step
  // against two of h/2, whose difference is 15/16 of the step's error for
  // a smooth motion; max over coordinates, scaled as in the metric (as the
  // integrator's local_error). Unlike the integrator's embedded estimate it
  // has no blind spot where the third-order solution happens to be good.
  // Leaves the whole step in q_whole_, v_whole_ (taken last, so that rk4_'s
  // closure is at its end, as after a plain step).
  double step_error_of(const VecX& q, const VecX& v, const VecX& u, double h) {
    q_whole_ = q, v_whole_ = v, q_halves_ = q, v_halves_ = v;
    rk4_.step(problem_.model, q_halves_, v_halves_, u, h / 2);
    rk4_.step(problem_.model, q_halves_, v_halves_, u, h / 2);
    rk4_.step(problem_.model, q_whole_, v_whole_, u, h);
    const VecX& scale = manifold_.scale();
    const int nq = problem_.model.nq();
    double error = 0.0;
    for (int i = 0; i < nq; ++i)
      error = std::max({error, scale[i] * std::abs(q_whole_[i] - q_halves_[i]),
                        scale[nq + i] * std::abs(v_whole_[i] - v_halves_[i])});
    return 16.0 / 15.0 * error;
  }

  // Projected RK4 with fixed steps: the end state is a smooth function of
  // the actions, as finite differences need (the atlas integrator's chart
  // switches would add jumps of the integration error's size).
  static constexpr double kStep = 0.008;

  bool is_duration(int i) const { return adjust_durations_ && i % per_segment() == problem_.model.na(); }

  // The first segment whose parameters differ from the previous call's.
  std::size_t first_change(const Eigen::Ref<const VecX>& p) const {
    const int per = per_segment();
    for (std::size_t j = 0; j < segments_.size(); ++j)
      if (p.segment(j * per, per) != last_p_.segment(j * per, per)) return j;
    return segments_.size();
  }

  // How far (q, v) lies beyond the limits tightened by kSafety, squared and
  // in metric units (the margin relative to itself); composes x (with b).
  // Called right after rk4_'s step to (q, v): its closure is at q.
  // Refusing infeasible motions outright would leave the least squares blind
  // where the best closing runs along a limit (a rate at its maximum, the
  // margin), as bang-bang plans often do; the excess shows it the way back.
  double excess(const VecX& q, const VecX& v, VecX& x) {
    const Model& m = problem_.model;
    const VecX& scale = manifold_.scale();
    double sum = 0.0;
    auto add = [&](double e) { sum += e > 0.0 ? e * e : 0.0; };
    for (int i = 0; i < m.nq(); ++i) {
      const Joint& joint = m.joints[i];
      add(scale[m.nq() + i] * (std::abs(v[i]) - (1.0 - kSafety) * joint.velocity_limit));
      if (joint.lower) add(scale[i] * (*joint.lower + kSafety - q[i]));
      if (joint.upper) add(scale[i] * (q[i] - *joint.upper + kSafety));
    }
    double b = 0.0;
    if (manifold_.has_b()) {
      const double det = singularity_function_from_closure(m, rk4_.dynamics);  // the last step's closure, at q
      add((1.0 + kSafety) - det_sign_ * det / problem_.avoidance.margin);
      b = 1.0 / det;
    }
    manifold_.compose(q, v, b, x);
    return sum;
  }

  // Distance and approach speed at (q, v) into distance_, speed_.
  void probe(const VecX& q, const VecX& v) {
    distance_ = collisions_.distance(q).distance;
    speed_ = collisions_.approach_speed(q, v);
  }

  // By how much the step of h that ended at (q, v) sweeps into the clearance
  // (tightened by kSafety metres), squared and scaled as a slide of 1 m's
  // range; records whether the step kept the real clearance.
  double sweep_excess(const VecX& q, const VecX& v, double h) {
    if (!collisions_.active()) return 0.0;
    const double d0 = distance_, s0 = speed_;
    probe(q, v);
    const double c = collisions_.clearance();
    clear_ = clear_ && sweep_keeps_clearance(d0, s0, distance_, speed_, h, c);
    const double swept = std::min(distance_, 0.5 * (d0 + distance_ - std::max(s0, speed_) * std::abs(h)));
    const double e = 2.0 * std::numbers::pi * (c + kSafety - swept);
    return e > 0.0 ? e * e : 0.0;
  }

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

// A sample's state as recorded (with its b).
VecX recorded_state(const StateManifold& manifold, const Sample& s) {
  return manifold.compose(s.q, s.v, s.b.value_or(0.0));
}

// How many segments, counted from the junction outwards, re-simulate
// feasibly on their own with their planned actions. The fine fixed steps
// can find a limit crossed between two of the planner's samples (a rate
// peaking at 25.03 rad/s between samples at 24.98), and their longer steps
// sweep more near an obstacle: such a segment and
// those beyond it cannot be part of the adjusted chain.
int usable_segments(const Problem& problem, const StateManifold& manifold, CollisionChecker& collisions,
                    const Trajectory& t, const std::vector<Segment>& outwards, int direction, bool adjust_durations) {
  for (std::size_t i = 0; i < outwards.size(); ++i) {
    const Segment& s = outwards[i];
    Side alone(problem, manifold, collisions, {s}, direction,
               recorded_state(manifold, t.samples[direction > 0 ? s.first : s.last]), adjust_durations);
    VecX x_end;
    double violation = 0.0;
    if (!alone.simulate(alone.initial(), x_end, violation) || violation > 0.0) return static_cast<int>(i);
  }
  return static_cast<int>(outwards.size());
}

// The motions of both sides at a solution: (signed time from the side's
// fixed end, state) per step, and the action of each step.
struct SideMotion {
  std::vector<std::pair<double, VecX>> states;
  std::vector<VecX> actions;
};

// Whether a side's motion from `from` keeps the limits at its states and
// between them (each step followed by its cubic Hermite interpolant, as
// the planner's integrator holds its steps; `check` holds both).
bool within_limits(const StateManifold& manifold, const VecX& from, const SideMotion& side) {
  ManifoldData start(manifold), end(manifold);
  const VecX* previous = &from;
  double t = 0.0;
  for (std::size_t i = 0; i < side.states.size(); ++i) {
    const auto& [time, x] = side.states[i];
    if (state_limits(manifold, x) != StepStatus::ok) return false;
    try {
      manifold.vector_field(*previous, side.actions[i], start);
      manifold.vector_field(x, side.actions[i], end);
    } catch (const NumericalError&) {
      return false;
    }
    if (state_limits_between(manifold, *previous, x, start.dx, end.dx, time - t) != StepStatus::ok) return false;
    previous = &x;
    t = time;
  }
  return true;
}

// The trajectory with samples (first, end) replaced by the two sides'
// motions: samples up to `first`, the forward side, the backward side in
// forward time, then the rest shifted by the change of duration. Returns
// the new junction index.
int splice(const StateManifold& manifold, Trajectory& t, int first, int end, const SideMotion& fwd,
           const SideMotion& bwd) {
  const int last = static_cast<int>(t.samples.size()) - 1;
  std::vector<Sample> samples(t.samples.begin(), t.samples.begin() + first + 1);
  const double t0 = t.samples[first].t;
  for (std::size_t i = 0; i < fwd.states.size(); ++i) {
    samples.back().u = fwd.actions[i];
    samples.push_back(make_sample(manifold, t0 + fwd.states[i].first, fwd.states[i].second, fwd.actions[i]));
  }
  const int junction = static_cast<int>(samples.size()) - 1;
  const double t_junction = samples.back().t;
  const double backward_span = bwd.states.empty() ? 0.0 : -bwd.states.back().first;
  // bwd runs from `end` back to the junction: reversed, state i is followed
  // by state i - 1 under the action of step i.
  for (int i = static_cast<int>(bwd.states.size()) - 1; i >= 0; --i) {
    // bwd times are negative; span + time is exactly 0 at the junction.
    const double time = t_junction + (backward_span + bwd.states[i].first);
    samples.push_back(make_sample(manifold, time, bwd.states[i].second, bwd.actions[i]));
  }
  // Without a backward side (end = k + 1) the shifted sample `end` is the
  // junction's partner, at t_junction.
  const double shift = t_junction + backward_span - t.samples[end].t;
  for (int i = end; i <= last; ++i) {
    samples.push_back(t.samples[i]);
    samples.back().t += shift;
  }
  samples[junction].u = samples[junction + 1].u;  // the zero-length interval carries the next action
  t.samples = std::move(samples);
  return junction;
}

// Refines the segments of `side` whose largest step error exceeds
// `accuracy`; true when it refined any.
bool refine_inaccurate(Side& side, const std::vector<double>& step_errors, double accuracy) {
  bool refined = false;
  for (std::size_t j = 0; j < step_errors.size(); ++j) {
    if (step_errors[j] <= accuracy) continue;
    side.refine(j);
    refined = true;
  }
  return refined;
}

// How often a closing's steps are refined before the attempt is given up.
constexpr int kMaxRefinements = 3;

// Closing one trajectory's gap: its segments on both sides of the junction,
// and attempts with a given number of adjusted actions.
//
// The two sides are independent until their ends are compared: each has its
// own collision checker, and where both are simulated (a step's trial, the
// check at the solution) they run at once on `fork_join`'s two threads, the
// forward side on the caller's; a fresh Jacobian's columns are shared.
class GapCloser {
 public:
  GapCloser(const Problem& problem, const Trajectory& t, const GapClosingSettings& settings, ForkJoin& fork_join,
            bool own_jacobian)
      : problem_(problem),
        settings_(settings),
        fork_join_(fork_join),
        own_jacobian_(own_jacobian),
        manifold_(problem.model, problem.avoidance),
        metric_(manifold_),
        collisions_f_(problem.model, problem.obstacles, problem.collisions),
        collisions_b_(problem.model, problem.obstacles, problem.collisions),
        k_(t.junction->index) {
    const int last = static_cast<int>(t.samples.size()) - 1;
    before_ = segments_of(t, 0, k_);
    after_ = segments_of(t, k_ + 1, last);
    const int largest = *std::max_element(settings.segments.begin(), settings.segments.end());
    const std::vector<Segment> before_outwards(before_.rbegin(),
                                               before_.rbegin() + std::min<int>(largest, before_.size()));
    const std::vector<Segment> after_outwards(after_.begin(), after_.begin() + std::min<int>(largest, after_.size()));
    fork_join.run(
        [&] {
          usable_before_ =
              usable_segments(problem, manifold_, collisions_f_, t, before_outwards, +1, settings.adjust_durations);
        },
        [&] {
          usable_after_ =
              usable_segments(problem, manifold_, collisions_b_, t, after_outwards, -1, settings.adjust_durations);
        });
  }

  double gap(const Trajectory& t, int junction) const {
    return metric_.distance(recorded_state(manifold_, t.samples[junction]),
                            recorded_state(manifold_, t.samples[junction + 1]));
  }

  // How many actions before and after the junction to adjust for `wanted`
  // in all: half on each side where there are usable ones; the other side
  // takes what one side cannot.
  std::pair<int, int> split(int wanted) const {
    int m_after = std::min(wanted / 2, usable_after_);
    const int m_before = std::min(wanted - m_after, usable_before_);
    m_after = std::min(wanted - m_before, usable_after_);
    return {m_before, m_after};
  }

  // One attempt with m_before + m_after adjusted actions; splices the
  // result into t and returns true when it closes the gap within the limits.
  bool attempt(int m_before, int m_after, Trajectory& t, GapClosingResult& result,
               const Termination& termination) const;

 private:
  const Problem& problem_;
  const GapClosingSettings& settings_;
  ForkJoin& fork_join_;
  bool own_jacobian_;  // the closer's Jacobian, its columns shared by the threads
  StateManifold manifold_;
  StateMetric metric_;
  mutable CollisionChecker collisions_f_, collisions_b_;  // scratch of the attempts' sides
  int k_;
  std::vector<Segment> before_, after_;
  int usable_before_ = 0, usable_after_ = 0;
};

bool GapCloser::attempt(int m_before, int m_after, Trajectory& t, GapClosingResult& result,
                        const Termination& termination) const {
  const int rows = 2 * problem_.model.nq() + 2;  // the gap, then each side's limit excess
  const int first = m_before == 0 ? k_ : before_[before_.size() - m_before].first;
  const int end = m_after == 0 ? k_ + 1 : after_[m_after - 1].last;
  // The forward side starts at sample `first`; the backward side at `end`,
  // its segments in the order it meets them (nearest to `end` first).
  // Each side built on the thread that simulates it (as the planner's
  // growers, atlas_rrt.cpp: built on one, they shared cache lines).
  // Each thread also has a copy of the other's side (with its own thread's
  // collision checker) for the Jacobian's columns.
  const std::vector<Segment> forward_segments(before_.end() - m_before, before_.end());
  const std::vector<Segment> backward_segments(std::make_reverse_iterator(after_.begin() + m_after),
                                               std::make_reverse_iterator(after_.begin()));
  const VecX x_first = recorded_state(manifold_, t.samples[first]), x_end = recorded_state(manifold_, t.samples[end]);
  std::optional<Side> forward_side, backward_side, forward_copy, backward_copy;
  const auto build = [&](std::optional<Side>& side, CollisionChecker& collisions, bool is_forward) {
    side.emplace(problem_, manifold_, collisions, is_forward ? forward_segments : backward_segments,
                 is_forward ? +1 : -1, is_forward ? x_first : x_end, settings_.adjust_durations);
  };
  fork_join_.run(
      [&] {
        build(forward_side, collisions_f_, true);
        build(backward_copy, collisions_f_, false);
      },
      [&] {
        build(backward_side, collisions_b_, false);
        build(forward_copy, collisions_b_, true);
      });
  Side& forward = *forward_side;
  Side& backward = *backward_side;
  const int nf = forward.size(), nb = backward.size();
  VecX p(nf + nb), lo(nf + nb), hi(nf + nb);
  p << forward.initial(), backward.initial();
  for (int i = 0; i < nf + nb; ++i) {
    const Side& side = i < nf ? forward : backward;
    lo[i] = side.lower(i < nf ? i : i - nf);
    hi[i] = side.upper(i < nf ? i : i - nf);
  }
  VecX xf, xb;
  double excess_f = 0.0, excess_b = 0.0;
  // r from both ends and excesses.
  const auto compose = [&](const VecX& end_f, double e_f, const VecX& end_b, double e_b, VecX& r) {
    metric_.difference(end_f, end_b, r.head(rows - 2));
    r[rows - 2] = kViolationWeight * e_f;
    r[rows - 1] = kViolationWeight * e_b;
  };
  // Both ends at params, the sides at once.
  const auto simulate_both = [&](const VecX& params) {
    bool ok_f = false, ok_b = false;
    fork_join_.run([&] { ok_f = forward.simulate(params.head(nf), xf, excess_f); },
                   [&] { ok_b = backward.simulate(params.tail(nb), xb, excess_b); });
    return ok_f && ok_b;
  };
  const Residual residual = [&](const VecX& params, VecX& r) {
    if (!simulate_both(params)) return false;
    compose(xf, excess_f, xb, excess_b, r);
    return true;
  };
  // A column changes one side's parameters only: it is taken against the
  // other side's end at params, which gives the very numbers of
  // forward_differences over r. Both threads take columns, the costliest
  // (most steps to re-simulate) first, each with its own copy of either
  // side: the sides are seldom equal, nor are the machine's cores.
  std::vector<int> order(nf + nb);
  std::vector<int> cost(nf + nb);
  const Jacobian jacobian = [&](const VecX& params, const VecX& r, MatX& J, long& evaluations) {
    if (!simulate_both(params)) return false;
    fork_join_.run([&] { backward_copy->take_motion_of(backward); }, [&] { forward_copy->take_motion_of(forward); });
    for (int i = 0; i < nf + nb; ++i) {
      const Side& side = i < nf ? forward : backward;
      cost[i] = side.steps_from(side.segment_of(i < nf ? i : i - nf));
      order[i] = i;
    }
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return cost[a] > cost[b]; });
    std::atomic<int> next{0};
    std::atomic<bool> ok{true};
    const auto columns = [&](Side& f, Side& b, long& count) {
      VecX end(xf.size());
      double e = 0.0;
      for (int k; ok.load(std::memory_order_relaxed) && (k = next.fetch_add(1)) < nf + nb;) {
        const int i = order[k];
        const bool is_forward = i < nf;
        Side& side = is_forward ? f : b;
        const Residual moved = [&](const VecX& at, VecX& r_at) {
          if (!side.simulate(is_forward ? at.head(nf) : at.tail(nb), end, e)) return false;
          if (is_forward)
            compose(end, e, xb, excess_b, r_at);
          else
            compose(xf, excess_f, end, e, r_at);
          return true;
        };
        if (!forward_differences(moved, params, r, hi, i, i + 1, termination, J, count)) ok = false;
      }
    };
    long evaluations_b = 0;
    fork_join_.run([&] { columns(forward, *backward_copy, evaluations); },
                   [&] { columns(*forward_copy, backward, evaluations_b); });
    evaluations += evaluations_b;
    return ok.load();
  };
  const BoxLeastSquaresSettings solver{settings_.max_iterations, settings_.tolerance};
  // The motions at the solution (as the last residual), kept only if their
  // steps are accurate, they close the gap and every state is within the
  // limits. Where they close it, segments whose fixed steps are too long
  // for the integrator's local_error get twice as many, and the actions are
  // solved again from where they are.
  const double accuracy = problem_.planner.integration.local_error;  // 0: not checked
  std::vector<double> errors_f, errors_b;
  SideMotion fwd, bwd;
  for (int refinement = 0;; ++refinement) {
    result.iterations +=
        box_least_squares(residual, lo, hi, rows, solver, termination, p, own_jacobian_ ? jacobian : nullptr)
            .iterations;
    fwd = {}, bwd = {};
    bool ok_f = false, ok_b = false;
    fork_join_.run(
        [&] {
          ok_f = forward.simulate(p.head(nf), xf, excess_f, &fwd.states, &fwd.actions,
                                  accuracy > 0.0 ? &errors_f : nullptr);
        },
        [&] {
          ok_b = backward.simulate(p.tail(nb), xb, excess_b, &bwd.states, &bwd.actions,
                                   accuracy > 0.0 ? &errors_b : nullptr);
        });
    if (!ok_f || !ok_b) return false;
    if (metric_.distance(xf, xb) > settings_.accept) break;  // not closed: finer steps would not help
    const bool refined_f = refine_inaccurate(forward, errors_f, accuracy);
    const bool refined_b = refine_inaccurate(backward, errors_b, accuracy);
    if (!refined_f && !refined_b) break;
    if (refinement == kMaxRefinements || termination()) return false;
  }
  result.gap_after = std::min(result.gap_after, metric_.distance(xf, xb));
  if (metric_.distance(xf, xb) > settings_.accept || !within_limits(manifold_, x_first, fwd) ||
      !within_limits(manifold_, x_end, bwd) || !forward.clear() || !backward.clear())
    return false;
  const int junction = splice(manifold_, t, first, end, fwd, bwd);
  result.gap_after = gap(t, junction);
  t.junction = Junction{junction, result.gap_after, result.gap_before};
  return true;
}

}  // namespace

GapClosingResult close_gap(const Problem& problem, Trajectory& t, const GapClosingSettings& settings,
                           const Termination& termination) {
  detail::ForkJoin one_thread(false);
  return detail::close_gap(problem, t, settings, termination, one_thread);
}

GapClosingResult detail::close_gap(const Problem& problem, Trajectory& t, const GapClosingSettings& settings,
                                   const Termination& termination, ForkJoin& fork_join, bool own_jacobian) {
  const auto clock_start = std::chrono::steady_clock::now();
  GapClosingResult result;
  if (!t.junction) {
    result.message = "no junction";
    return result;
  }
  result.attempted = true;
  if (settings.segments.empty()) {
    result.message = "no action counts to try (settings.segments is empty)";
    return result;
  }
  const GapCloser closer(problem, t, settings, fork_join, own_jacobian);
  result.gap_before = result.gap_after = closer.gap(t, t.junction->index);
  result.closed = result.gap_before <= settings.accept;  // then there is nothing to close
  for (int wanted : settings.segments) {
    if (result.closed) break;
    if (termination()) {
      result.stopped = true;
      break;
    }
    const auto [m_before, m_after] = closer.split(wanted);
    if (m_before + m_after <= result.segments) continue;  // nothing more to adjust
    result.segments = m_before + m_after;
    result.closed = closer.attempt(m_before, m_after, t, result, termination);
  }
  result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  result.stopped = result.stopped || (!result.closed && termination());  // also within an attempt
  if (!result.closed)
    result.message = fmt::format("the gap stayed at {:.3g} (> {:.0e}){}; the raw plan is kept", result.gap_after,
                                 settings.accept, result.stopped ? " when the time limit was reached" : "");
  return result;
}

}  // namespace kinoatlas
