#include "gap_closing_side.hpp"

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/manifold/integrator.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace kinoatlas::detail {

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

VecX recorded_state(const StateManifold& manifold, const Sample& s) {
  return manifold.compose(s.q, s.v, s.b.value_or(0.0));
}

Side::Side(const Problem& problem, const StateManifold& manifold, CollisionChecker& collisions,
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

VecX Side::initial() const {
  VecX p(size());
  for (std::size_t j = 0; j < segments_.size(); ++j) {
    p.segment(j * per_segment(), problem_.model.na()) = segments_[j].u.cwiseQuotient(limit_);
    if (adjust_durations_) p[j * per_segment() + problem_.model.na()] = 1.0;
  }
  return p;
}

bool Side::simulate(const Eigen::Ref<const VecX>& p, VecX& x_end, double& violation,
                    std::vector<std::pair<double, VecX>>* record, std::vector<VecX>* actions,
                    std::vector<double>* step_error) {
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

void Side::take_motion_of(const Side& side) {
  segments_ = side.segments_;
  checkpoints_ = side.checkpoints_;
  valid_ = side.valid_;
  last_p_ = side.last_p_, last_end_ = side.last_end_;
  last_violation_ = side.last_violation_;
  last_ok_ = side.last_ok_;
}

int Side::steps_from(std::size_t j) const {
  int steps = 0;
  for (std::size_t k = j; k < segments_.size(); ++k) steps += segments_[k].steps;
  return steps;
}

void Side::refine(std::size_t j) {
  segments_[j].steps *= 2;
  valid_ = 0;
  last_ok_ = false;
}

// The error of one step of h from (q, v) by step doubling: the step
// against two of h/2, whose difference is 15/16 of the step's error for
// a smooth motion; max over coordinates, scaled as in the metric (as the
// integrator's local_error). Unlike the integrator's embedded estimate it
// has no blind spot where the third-order solution happens to be good.
// Leaves the whole step in q_whole_, v_whole_ (taken last, so that rk4_'s
// closure is at its end, as after a plain step).
double Side::step_error_of(const VecX& q, const VecX& v, const VecX& u, double h) {
  q_whole_ = q, v_whole_ = v, q_halves_ = q, v_halves_ = v;
  rk4_.step(problem_.model, q_halves_, v_halves_, u, h / 2);
  rk4_.step(problem_.model, q_halves_, v_halves_, u, h / 2);
  rk4_.step(problem_.model, q_whole_, v_whole_, u, h);
  const VecX& scale = manifold_.scale();
  const int nq = problem_.model.nq();
  double error = 0.0;
  for (int i = 0; i < nq; ++i)
    error = std::max(
        {error, scale[i] * std::abs(q_whole_[i] - q_halves_[i]), scale[nq + i] * std::abs(v_whole_[i] - v_halves_[i])});
  return 16.0 / 15.0 * error;
}

// The first segment whose parameters differ from the previous call's.
std::size_t Side::first_change(const Eigen::Ref<const VecX>& p) const {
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
double Side::excess(const VecX& q, const VecX& v, VecX& x) {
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
void Side::probe(const VecX& q, const VecX& v) {
  distance_ = collisions_.distance(q).distance;
  speed_ = collisions_.approach_speed(q, v);
}

// By how much the step of h that ended at (q, v) sweeps into the clearance
// (tightened by kSafety metres), squared and scaled as a slide of 1 m's
// range; records whether the step kept the real clearance.
double Side::sweep_excess(const VecX& q, const VecX& v, double h) {
  if (!collisions_.active()) return 0.0;
  const double d0 = distance_, s0 = speed_;
  probe(q, v);
  const double c = collisions_.clearance();
  clear_ = clear_ && sweep_keeps_clearance(d0, s0, distance_, speed_, h, c);
  const double swept = std::min(distance_, 0.5 * (d0 + distance_ - std::max(s0, speed_) * std::abs(h)));
  const double e = 2.0 * std::numbers::pi * (c + kSafety - swept);
  return e > 0.0 ? e * e : 0.0;
}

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

}  // namespace kinoatlas::detail
