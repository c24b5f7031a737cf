#include <kinoatlas/error.hpp>
#include <kinoatlas/gap_closing.hpp>
#include <kinoatlas/integrator.hpp>
#include <kinoatlas/metric.hpp>
#include <kinoatlas/simulation.hpp>

#include <Eigen/Cholesky>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>

namespace kinoatlas {

namespace {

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
    if (segments.empty() || !(t.samples[i].u == segments.back().u))
      segments.push_back({i, i, t.samples[i].u, 0.0, 0});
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
class Side {
 public:
  Side(const Problem& problem, const StateManifold& manifold, std::vector<Segment> segments,
       int direction, const VecX& x0, bool adjust_durations)
      : problem_(problem), manifold_(manifold), rk4_(problem.model), dynamics_(problem.model),
        segments_(std::move(segments)), direction_(direction), x0_(x0),
        adjust_durations_(adjust_durations) {
    const Model& m = problem.model;
    if (manifold.has_b()) det_sign_ = singularity_function(m, manifold.q(x0), dynamics_) > 0.0 ? 1.0 : -1.0;
    limit_ = effort_limits(m);
    for (Segment& s : segments_)
      s.steps = std::max(2 * (s.last - s.first), static_cast<int>(std::ceil(s.duration / kStep)));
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
  // by how much the motion leaves the limits (slightly tightened; zero when
  // inside them); false when the dynamics fail. With `record`, every state
  // after x0 is appended with the time from x0 (signed) and the action of
  // its step.
  bool simulate(const Eigen::Ref<const VecX>& p, VecX& x_end, double& violation,
                std::vector<std::pair<double, VecX>>* record = nullptr,
                std::vector<VecX>* actions = nullptr) {
    VecX q = manifold_.q(x0_), v = manifold_.v(x0_);
    x_end = x0_;
    double t = 0.0, squared_excess = 0.0;
    for (std::size_t j = 0; j < segments_.size(); ++j) {
      const VecX u = action(p, j);
      const double h = direction_ * duration(p, j) / segments_[j].steps;
      for (int s = 0; s < segments_[j].steps; ++s) {
        try {
          rk4_.step(problem_.model, q, v, u, h);
        } catch (const NumericalError&) {
          return false;
        }
        t += h;
        squared_excess += excess(q, v, x_end);
        if (!x_end.allFinite()) return false;
        if (record) record->emplace_back(t, x_end);
        if (actions) actions->push_back(u);
      }
    }
    violation = std::sqrt(squared_excess);
    return true;
  }

 private:
  // Projected RK4 with fixed steps: the end state is a smooth function of
  // the actions, as finite differences need (the atlas integrator's chart
  // switches would add jumps of the integration error's size).
  static constexpr double kStep = 0.004;

  bool is_duration(int i) const { return adjust_durations_ && i % per_segment() == problem_.model.na(); }

  // How far (q, v) lies beyond the limits tightened by kSafety, squared and
  // in metric units (the margin relative to itself); composes x (with b).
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
      const double det = singularity_function(m, q, dynamics_);
      add((1.0 + kSafety) - det_sign_ * det / problem_.avoidance.margin);
      b = 1.0 / det;
    }
    x = manifold_.compose(q, v, b);
    return sum;
  }

  static constexpr double kSafety = 1e-4;

  const Problem& problem_;
  const StateManifold& manifold_;
  ProjectedRk4 rk4_;
  DynamicsData dynamics_;
  std::vector<Segment> segments_;
  int direction_;
  VecX x0_;
  bool adjust_durations_;
  VecX limit_;
  double det_sign_ = 1.0;  // the sheet of X the side stays on
};

// r(p) into r; false where r is not defined (the dynamics failed).
using Residual = std::function<bool(const VecX& p, VecX& r)>;

// Damped Gauss-Newton (Levenberg-Marquardt) within the box [lo, hi]. The
// Jacobian is taken by forward differences once and then kept up to date by
// Broyden's rank-one updates; it is taken afresh only when a step fails.
// p is updated in place; returns |r(p)| (infinity when r(p) is undefined).
double least_squares(const Residual& residual, const VecX& lo, const VecX& hi, int rows,
                     const GapClosingSettings& settings, VecX& p, int& iterations) {
  const int n = static_cast<int>(p.size());
  VecX r(rows), r_trial(rows);
  MatX jacobian(rows, n);
  if (!residual(p, r)) return std::numeric_limits<double>::infinity();
  auto finite_differences = [&] {
    for (int i = 0; i < n; ++i) {
      VecX p_i = p;
      const double h = p[i] + 1e-6 <= hi[i] ? 1e-6 : -1e-6;  // stay within the box
      p_i[i] += h;
      if (!residual(p_i, r_trial)) return false;
      jacobian.col(i) = (r_trial - r) / h;
    }
    return true;
  };
  if (!finite_differences()) return r.norm();
  bool fresh = true;
  double damping = 1e-3;
  // An attempt that has stalled (less than 10% progress in 20 steps) sits
  // in a local minimum: more steps would not help, more actions might.
  std::vector<double> history;
  for (int it = 0; it < settings.max_iterations && r.norm() > settings.tolerance; ++it) {
    history.push_back(r.norm());
    if (it >= 20 && history[it] > 0.9 * history[it - 20]) break;
    ++iterations;
    const MatX normal = jacobian.transpose() * jacobian;
    VecX gradient = jacobian.transpose() * r;
    MatX system = normal;
    system.diagonal().array() += damping * (1.0 + normal.diagonal().array());
    // A parameter at a bound that descent would push further out stays
    // there: left in the system, its clipped step would spoil the others'
    // (most of a bang-bang plan's forces sit at their limits).
    for (int i = 0; i < n; ++i) {
      if ((p[i] <= lo[i] && gradient[i] > 0.0) || (p[i] >= hi[i] && gradient[i] < 0.0)) {
        system.row(i).setZero();
        system.col(i).setZero();
        system(i, i) = 1.0;
        gradient[i] = 0.0;
      }
    }
    const VecX trial = (p - system.ldlt().solve(gradient)).cwiseMax(lo).cwiseMin(hi);
    if (residual(trial, r_trial) && r_trial.norm() < r.norm()) {
      const VecX step = trial - p;
      jacobian += (r_trial - r - jacobian * step) * step.transpose() / step.squaredNorm();
      p = trial;
      r = r_trial;
      damping = std::max(damping / 3.0, 1e-9);
      fresh = false;
    } else if (!fresh) {
      if (!finite_differences()) break;
      fresh = true;
    } else if ((damping *= 4.0) > 1e8) {
      break;
    }
  }
  return r.norm();
}

// A sample's state as recorded (with its b).
VecX recorded_state(const StateManifold& manifold, const Sample& s) {
  return manifold.compose(s.q, s.v, s.b.value_or(0.0));
}

// How many segments, counted from the junction outwards, re-simulate
// feasibly on their own with their planned actions. The fine fixed steps
// can find a limit crossed between two of the planner's samples (a rate
// peaking at 25.03 rad/s between samples at 24.98): such a segment and
// those beyond it cannot be part of the adjusted chain.
int usable_segments(const Problem& problem, const StateManifold& manifold, const Trajectory& t,
                    const std::vector<Segment>& outwards, int direction, bool adjust_durations) {
  for (std::size_t i = 0; i < outwards.size(); ++i) {
    const Segment& s = outwards[i];
    Side alone(problem, manifold, {s}, direction, recorded_state(manifold, t.samples[direction > 0 ? s.first : s.last]),
               adjust_durations);
    VecX x_end;
    double violation = 0.0;
    if (!alone.simulate(alone.initial(), x_end, violation) || violation > 0.0) return static_cast<int>(i);
  }
  return static_cast<int>(outwards.size());
}

}  // namespace

GapClosingResult close_gap(const Problem& problem, Trajectory& t, const GapClosingSettings& settings) {
  const auto clock_start = std::chrono::steady_clock::now();
  GapClosingResult result;
  if (!t.extra.contains("junction") || !t.extra["junction"].is_object()) {
    result.message = "no junction";
    return result;
  }
  result.attempted = true;
  const int k = t.extra["junction"]["index"].get<int>();
  const int last = static_cast<int>(t.samples.size()) - 1;
  const StateManifold manifold(problem.model, problem.avoidance);
  const StateMetric metric(manifold);
  const int rows = 2 * problem.model.nq() + 2;  // the gap, then each side's limit excess
  result.gap_before = metric.distance(recorded_state(manifold, t.samples[k]), recorded_state(manifold, t.samples[k + 1]));
  result.gap_after = result.gap_before;
  if (settings.segments.empty()) {
    result.message = "no action counts to try (settings.segments is empty)";
    return result;
  }
  const std::vector<Segment> before = segments_of(t, 0, k);
  const std::vector<Segment> after = segments_of(t, k + 1, last);
  const int largest = *std::max_element(settings.segments.begin(), settings.segments.end());
  const std::vector<Segment> before_outwards(before.rbegin(), before.rbegin() + std::min<int>(largest, before.size()));
  const std::vector<Segment> after_outwards(after.begin(), after.begin() + std::min<int>(largest, after.size()));
  const int usable_before = usable_segments(problem, manifold, t, before_outwards, +1, settings.adjust_durations);
  const int usable_after = usable_segments(problem, manifold, t, after_outwards, -1, settings.adjust_durations);

  for (int wanted : settings.segments) {
    // Half of the adjusted actions on each side of the junction, where there
    // are usable ones; the other side takes what one side cannot.
    int m_after = std::min(wanted / 2, usable_after);
    const int m_before = std::min(wanted - m_after, usable_before);
    m_after = std::min(wanted - m_before, usable_after);
    if (m_before + m_after <= result.segments) continue;  // nothing more to adjust
    result.segments = m_before + m_after;
    const int first = m_before == 0 ? k : before[before.size() - m_before].first;
    const int end = m_after == 0 ? k + 1 : after[m_after - 1].last;
    // The forward side starts at sample `first`; the backward side at `end`,
    // its segments in the order it meets them (nearest to `end` first).
    Side forward(problem, manifold, {before.end() - m_before, before.end()}, +1,
                 recorded_state(manifold, t.samples[first]), settings.adjust_durations);
    Side backward(problem, manifold, {std::make_reverse_iterator(after.begin() + m_after),
                                      std::make_reverse_iterator(after.begin())},
                  -1, recorded_state(manifold, t.samples[end]), settings.adjust_durations);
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
    const Residual residual = [&](const VecX& params, VecX& r) {
      if (!forward.simulate(params.head(nf), xf, excess_f) || !backward.simulate(params.tail(nb), xb, excess_b))
        return false;
      metric.difference(xf, xb, r.head(rows - 2));
      r[rows - 2] = kViolationWeight * excess_f;
      r[rows - 1] = kViolationWeight * excess_b;
      return true;
    };
    least_squares(residual, lo, hi, rows, settings, p, result.iterations);

    // The motions at the solution (as the last residual), kept only if
    // they close the gap and every state is within the limits.
    std::vector<std::pair<double, VecX>> fwd, bwd;
    std::vector<VecX> fwd_u, bwd_u;
    if (!forward.simulate(p.head(nf), xf, excess_f, &fwd, &fwd_u) ||
        !backward.simulate(p.tail(nb), xb, excess_b, &bwd, &bwd_u))
      continue;
    const double gap = metric.distance(xf, xb);
    result.gap_after = std::min(result.gap_after, gap);
    auto within_limits = [&](const std::vector<std::pair<double, VecX>>& states) {
      return std::all_of(states.begin(), states.end(),
                         [&](const auto& s) { return state_limits(manifold, s.second) == StepStatus::ok; });
    };
    if (gap > settings.accept || !within_limits(fwd) || !within_limits(bwd)) continue;

    // Splice: samples up to `first`, the forward side, the backward side in
    // forward time, then the rest shifted by the change of duration.
    std::vector<Sample> samples(t.samples.begin(), t.samples.begin() + first + 1);
    const double t0 = t.samples[first].t;
    for (std::size_t i = 0; i < fwd.size(); ++i) {
      samples.back().u = fwd_u[i];
      samples.push_back(make_sample(manifold, t0 + fwd[i].first, fwd[i].second, fwd_u[i]));
    }
    const int junction = static_cast<int>(samples.size()) - 1;
    const double t_junction = samples.back().t;
    const double backward_span = bwd.empty() ? 0.0 : -bwd.back().first;
    // bwd runs from `end` back to the junction: reversed, state i is followed
    // by state i - 1 under the action of step i.
    for (int i = static_cast<int>(bwd.size()) - 1; i >= 0; --i) {
      // bwd times are negative; span + time is exactly 0 at the junction.
      const double time = t_junction + (backward_span + bwd[i].first);
      samples.push_back(make_sample(manifold, time, bwd[i].second, bwd_u[i]));
    }
    if (bwd.empty()) samples.push_back(t.samples[k + 1]);
    const double shift = t_junction + backward_span - t.samples[end].t;
    for (int i = end; i <= last; ++i) {
      samples.push_back(t.samples[i]);
      samples.back().t += shift;
    }
    samples[junction].u = samples[junction + 1].u;  // the zero-length interval carries the next action
    t.samples = std::move(samples);
    result.closed = true;
    result.gap_after = metric.distance(recorded_state(manifold, t.samples[junction]),
                                       recorded_state(manifold, t.samples[junction + 1]));
    t.extra["junction"] = {{"index", junction}, {"gap", result.gap_after}, {"gap_before", result.gap_before}};
    break;
  }
  result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  if (!result.closed)
    result.message = fmt::format("the gap stayed at {:.3g} (> {:.0e}); the raw plan is kept",
                                 result.gap_after, settings.accept);
  return result;
}

nlohmann::json to_json(const GapClosingResult& r) {
  nlohmann::json j = {{"closed", r.closed},         {"gap_before", r.gap_before},
                      {"gap_after", r.gap_after},   {"segments", r.segments},
                      {"iterations", r.iterations}, {"time_s", r.time_s}};
  if (!r.message.empty()) j["message"] = r.message;
  return j;
}

}  // namespace kinoatlas
