#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/planning/gap_closing.hpp>
#include <kinoatlas/manifold/integrator.hpp>
#include <kinoatlas/manifold/metric.hpp>
#include <kinoatlas/manifold/manifold.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>

#include "core/fork_join.hpp"
#include "box_least_squares.hpp"
#include "gap_closing_side.hpp"
#include "parallel_gap_closing.hpp"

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
using detail::recorded_state;
using detail::Segment;
using detail::segments_of;
using detail::Side;
using detail::SideMotion;
using detail::within_limits;

// Weight of the limit excess against the gap in the residual.
constexpr double kViolationWeight = 10.0;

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
bool refine_inaccurate_segments(Side& side, const std::vector<double>& step_errors, double accuracy) {
  bool refined = false;
  for (std::size_t j = 0; j < step_errors.size(); ++j) {
    if (step_errors[j] <= accuracy) continue;
    side.refine(j);
    refined = true;
  }
  return refined;
}

// The two sides of one attempt and what the least squares asks of them:
// the residual (the gap between their ends, then each side's limit excess)
// and its Jacobian by forward differences.
//
// The sides are independent until their ends are compared: each has its
// own collision checker, and where both are simulated (a step's trial, the
// check at the solution) they run at once on `fork_join`'s two threads, the
// forward side on the caller's; a fresh Jacobian's columns are shared.
class ClosingSides {
 public:
  ClosingSides(const Problem& problem, const StateManifold& manifold, const StateMetric& metric, ForkJoin& fork_join,
               CollisionChecker& collisions_f, CollisionChecker& collisions_b,
               const std::vector<Segment>& forward_segments, const std::vector<Segment>& backward_segments,
               const VecX& x_first, const VecX& x_end, bool adjust_durations)
      : metric_(metric), fork_join_(fork_join), rows_(2 * problem.model.nq() + 2) {
    // Each side built on the thread that simulates it (as the planner's
    // growers, atlas_rrt.cpp: built on one, they shared cache lines), and
    // on each thread a copy of the other's side (with that thread's
    // collision checker) for the Jacobian's columns.
    const auto build = [&](std::optional<Side>& side, CollisionChecker& collisions, bool is_forward) {
      side.emplace(problem, manifold, collisions, is_forward ? forward_segments : backward_segments,
                   is_forward ? +1 : -1, is_forward ? x_first : x_end, adjust_durations);
    };
    fork_join_.run(
        [&] {
          build(forward_, collisions_f, true);
          build(backward_copy_, collisions_f, false);
        },
        [&] {
          build(backward_, collisions_b, false);
          build(forward_copy_, collisions_b, true);
        });
    nf_ = forward_->size(), nb_ = backward_->size();
  }

  int rows() const { return rows_; }
  VecX initial() const {
    VecX p(nf_ + nb_);
    p << forward_->initial(), backward_->initial();
    return p;
  }
  void bounds(VecX& lo, VecX& hi) const {
    lo.resize(nf_ + nb_), hi.resize(nf_ + nb_);
    for (int i = 0; i < nf_ + nb_; ++i) {
      const Side& side = i < nf_ ? *forward_ : *backward_;
      lo[i] = side.lower(i < nf_ ? i : i - nf_);
      hi[i] = side.upper(i < nf_ ? i : i - nf_);
    }
  }

  bool residual(const VecX& params, VecX& r) {
    if (!simulate_both(params)) return false;
    compose(xf_, excess_f_, xb_, excess_b_, r);
    return true;
  }

  // A column changes one side's parameters only: it is taken against the
  // other side's end at params, which gives the very numbers of
  // forward_differences over r. Both threads take columns, the costliest
  // (most steps to re-simulate) first, each with its own copy of either
  // side: the sides are seldom equal, nor are the machine's cores.
  bool jacobian(const VecX& params, const VecX& r, const VecX& hi, const Termination& termination, MatX& J,
                long& evaluations);

  // Both sides' motions at p, step by step; with accuracy > 0 each
  // segment's largest step error is kept for refine_inaccurate.
  bool solution(const VecX& p, double accuracy, SideMotion& fwd, SideMotion& bwd);
  // Refines the segments whose steps were less accurate than `accuracy`
  // at the last solution; true when it refined any.
  bool refine_inaccurate(double accuracy);

  double gap() const { return metric_.distance(xf_, xb_); }  // at the last simulation
  bool clear() const { return forward_->clear() && backward_->clear(); }

 private:
  bool simulate_both(const VecX& params) {
    bool ok_f = false, ok_b = false;
    fork_join_.run([&] { ok_f = forward_->simulate(params.head(nf_), xf_, excess_f_); },
                   [&] { ok_b = backward_->simulate(params.tail(nb_), xb_, excess_b_); });
    return ok_f && ok_b;
  }
  // r from both ends and excesses.
  void compose(const VecX& end_f, double e_f, const VecX& end_b, double e_b, VecX& r) const {
    metric_.difference(end_f, end_b, r.head(rows_ - 2));
    r[rows_ - 2] = kViolationWeight * e_f;
    r[rows_ - 1] = kViolationWeight * e_b;
  }

  const StateMetric& metric_;
  ForkJoin& fork_join_;
  int rows_;
  std::optional<Side> forward_, backward_, forward_copy_, backward_copy_;
  int nf_ = 0, nb_ = 0;
  VecX xf_, xb_;
  double excess_f_ = 0.0, excess_b_ = 0.0;
  std::vector<double> errors_f_, errors_b_;
  std::vector<int> order_, cost_;  // the Jacobian's columns, costliest first
};

bool ClosingSides::jacobian(const VecX& params, const VecX& r, const VecX& hi, const Termination& termination, MatX& J,
                            long& evaluations) {
  if (!simulate_both(params)) return false;
  Side& forward = *forward_;
  Side& backward = *backward_;
  fork_join_.run([&] { backward_copy_->take_motion_of(backward); }, [&] { forward_copy_->take_motion_of(forward); });
  const int n = nf_ + nb_;
  order_.resize(n), cost_.resize(n);
  for (int i = 0; i < n; ++i) {
    const Side& side = i < nf_ ? forward : backward;
    cost_[i] = side.steps_from(side.segment_of(i < nf_ ? i : i - nf_));
    order_[i] = i;
  }
  std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) { return cost_[a] > cost_[b]; });
  std::atomic<int> next{0};
  std::atomic<bool> ok{true};
  const auto columns = [&](Side& f, Side& b, long& count) {
    VecX end(xf_.size());
    double e = 0.0;
    for (int k; ok.load(std::memory_order_relaxed) && (k = next.fetch_add(1)) < n;) {
      const int i = order_[k];
      const bool is_forward = i < nf_;
      Side& side = is_forward ? f : b;
      const Residual moved = [&](const VecX& at, VecX& r_at) {
        if (!side.simulate(is_forward ? at.head(nf_) : at.tail(nb_), end, e)) return false;
        if (is_forward)
          compose(end, e, xb_, excess_b_, r_at);
        else
          compose(xf_, excess_f_, end, e, r_at);
        return true;
      };
      if (!forward_differences(moved, params, r, hi, i, i + 1, termination, J, count)) ok = false;
    }
  };
  long evaluations_b = 0;
  fork_join_.run([&] { columns(forward, *backward_copy_, evaluations); },
                 [&] { columns(*forward_copy_, backward, evaluations_b); });
  evaluations += evaluations_b;
  return ok.load();
}

bool ClosingSides::solution(const VecX& p, double accuracy, SideMotion& fwd, SideMotion& bwd) {
  fwd = {}, bwd = {};
  bool ok_f = false, ok_b = false;
  fork_join_.run(
      [&] {
        ok_f = forward_->simulate(p.head(nf_), xf_, excess_f_, &fwd.states, &fwd.actions,
                                  accuracy > 0.0 ? &errors_f_ : nullptr);
      },
      [&] {
        ok_b = backward_->simulate(p.tail(nb_), xb_, excess_b_, &bwd.states, &bwd.actions,
                                   accuracy > 0.0 ? &errors_b_ : nullptr);
      });
  return ok_f && ok_b;
}

bool ClosingSides::refine_inaccurate(double accuracy) {
  const bool refined_f = refine_inaccurate_segments(*forward_, errors_f_, accuracy);
  const bool refined_b = refine_inaccurate_segments(*backward_, errors_b_, accuracy);
  return refined_f || refined_b;
}

// How often a closing's steps are refined before the attempt is given up.
constexpr int kMaxRefinements = 3;

// Closing one trajectory's gap: its segments on both sides of the junction,
// and attempts with a given number of adjusted actions.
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
  const int first = m_before == 0 ? k_ : before_[before_.size() - m_before].first;
  const int end = m_after == 0 ? k_ + 1 : after_[m_after - 1].last;
  // The forward side starts at sample `first`; the backward side at `end`,
  // its segments in the order it meets them (nearest to `end` first).
  const std::vector<Segment> forward_segments(before_.end() - m_before, before_.end());
  const std::vector<Segment> backward_segments(std::make_reverse_iterator(after_.begin() + m_after),
                                               std::make_reverse_iterator(after_.begin()));
  const VecX x_first = recorded_state(manifold_, t.samples[first]), x_end = recorded_state(manifold_, t.samples[end]);
  ClosingSides sides(problem_, manifold_, metric_, fork_join_, collisions_f_, collisions_b_, forward_segments,
                     backward_segments, x_first, x_end, settings_.adjust_durations);
  VecX p = sides.initial(), lo, hi;
  sides.bounds(lo, hi);
  const Residual residual = [&](const VecX& params, VecX& r) { return sides.residual(params, r); };
  const Jacobian jacobian = [&](const VecX& params, const VecX& r, MatX& J, long& evaluations) {
    return sides.jacobian(params, r, hi, termination, J, evaluations);
  };
  const BoxLeastSquaresSettings solver{settings_.max_iterations, settings_.tolerance};
  // The motions at the solution (as the last residual), kept only if their
  // steps are accurate, they close the gap and every state is within the
  // limits. Where they close it, segments whose fixed steps are too long
  // for the integrator's local_error get twice as many, and the actions are
  // solved again from where they are.
  const double accuracy = problem_.planner.integration.local_error;  // 0: not checked
  SideMotion fwd, bwd;
  for (int refinement = 0;; ++refinement) {
    result.iterations +=
        box_least_squares(residual, lo, hi, sides.rows(), solver, termination, p, own_jacobian_ ? jacobian : nullptr)
            .iterations;
    if (!sides.solution(p, accuracy, fwd, bwd)) return false;
    if (sides.gap() > settings_.accept) break;  // not closed: finer steps would not help
    if (!sides.refine_inaccurate(accuracy)) break;
    if (refinement == kMaxRefinements || termination()) return false;
  }
  result.gap_after = std::min(result.gap_after, sides.gap());
  if (sides.gap() > settings_.accept || !within_limits(manifold_, x_first, fwd) ||
      !within_limits(manifold_, x_end, bwd) || !sides.clear())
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
