#include "optimization/seed_grid.hpp"

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace kinoatlas::detail {

namespace {

constexpr double kSeedStep = 1e-3;  // s, the re-simulation's longest step between a sample and a grid time

// The seed's state at time t: re-simulated from the last sample at or
// before t under its action (the sample itself where that fails).
class SeedMotion {
 public:
  SeedMotion(const Model& model, const Trajectory& seed) : model_(model), seed_(seed), rk4_(model) {}

  void state(double t, Eigen::Ref<VecX> x) {
    const Sample& s = sample_before(t);
    VecX q = s.q, v = s.v;
    const double span = t - s.t;
    const int steps = static_cast<int>(std::ceil(span / kSeedStep));
    try {
      for (int i = 0; i < steps; ++i) rk4_.step(model_, q, v, s.u, span / steps);
    } catch (const NumericalError&) {
      q = s.q;
      v = s.v;
    }
    x << q, v;
  }

  // The mean action over [a, b).
  VecX mean_action(double a, double b) const {
    VecX sum = VecX::Zero(model_.na());
    const auto& samples = seed_.samples;
    for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
      const double overlap = std::min(b, samples[i + 1].t) - std::max(a, samples[i].t);
      if (overlap > 0.0) sum += overlap * samples[i].u;
    }
    return sum / (b - a);
  }

 private:
  // The last sample at or before t (the later of a junction's two).
  const Sample& sample_before(double t) const {
    const auto& samples = seed_.samples;
    auto it = std::upper_bound(samples.begin(), samples.end(), t, [](double x, const Sample& s) { return x < s.t; });
    return it == samples.begin() ? samples.front() : *std::prev(it);
  }

  const Model& model_;
  const Trajectory& seed_;
  ProjectedRk4 rk4_;
};

// q with each revolute angle moved by whole turns to lie nearest `near`
// (plans wrap their angles; the metric measures them modulo a turn).
VecX turns_near(const Model& model, const VecX& q, const VecX& near) {
  VecX out = q;
  constexpr double turn = 2.0 * std::numbers::pi;
  for (int j = 0; j < model.nq(); ++j)
    if (model.joints[j].type == JointType::revolute) out[j] += turn * std::round((near[j] - q[j]) / turn);
  return out;
}

// The seed with its angles unwrapped into continuous curves from the start's.
Trajectory unwrapped(const Model& model, const Trajectory& seed, const VecX& start_q) {
  Trajectory t = seed;
  const VecX* previous = &start_q;
  for (Sample& s : t.samples) {
    s.q = turns_near(model, s.q, *previous);
    previous = &s.q;
  }
  return t;
}

}  // namespace

SeedGrid seed_grid(const Problem& problem, const Trajectory& seed, const std::vector<double>& mesh, double duration) {
  const Model& model = problem.model;
  const int intervals = static_cast<int>(mesh.size());
  const GridLayout l{model.nq(), model.na(), intervals};
  SeedGrid grid;
  grid.z = VecX::Zero(l.variables());
  const Trajectory continuous = unwrapped(model, seed, problem.start_q);
  SeedMotion motion(model, continuous);
  const double span = seed.duration();
  const double rate_scale = seed.duration() / duration;  // re-timing scales the rates
  auto place = [&](int column, double t) {
    auto x = grid.z.segment(column, l.state());
    motion.state(t, x);
    x.tail(l.nq) *= rate_scale;
  };
  double t = seed.samples.front().t;
  for (int k = 0; k < intervals; ++k) {
    const double next = t + mesh[k] * span;
    place(l.node(k), t);
    place(l.midpoint(k), 0.5 * (t + next));
    grid.z.segment(l.action(k), l.na) = motion.mean_action(t, next);
    t = next;
  }
  grid.start.resize(l.state());
  grid.start << problem.start_q, problem.start_v;
  grid.goal.resize(l.state());
  grid.goal << turns_near(model, problem.goal_q, continuous.samples.back().q), problem.goal_v;
  grid.z.segment(l.node(0), l.state()) = grid.start;
  grid.z.segment(l.node(intervals), l.state()) = grid.goal;
  grid.z[l.duration()] = duration;
  DynamicsData data(model);
  grid.sign = singularity_function(model, problem.start_q, data) < 0.0 ? -1.0 : 1.0;
  return grid;
}

}  // namespace kinoatlas::detail
