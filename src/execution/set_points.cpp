#include <kinoatlas/core/error.hpp>
#include <kinoatlas/execution/set_points.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>

#include <fmt/format.h>

#include <cmath>

namespace kinoatlas {

namespace {

constexpr double kSameTime = 1e-9;  // s

// Walks the motion forward from one sample's state, recording a row at
// each set-point time it reaches. A row's effort is the mean of the
// inverse dynamics over its period [t_k, t_k + 1/rate) (clipped at the
// motion's end): each interval adds its share to the rows whose period it
// overlaps, evaluated at its start (inverse dynamics is constant along an
// interval: its action).
class Resampler {
 public:
  Resampler(const Model& model, SetPoints& out, double duration)
      : model_(model), out_(out), rk4_(model), ddq_(model.nq()), duration_(duration) {}

  void start_interval(const Sample& s, double begin, double end) {
    q_ = s.q;
    v_ = s.v;
    u_ = s.u;
    t_ = begin;
    end_ = end;
    if (last_ >= 0 && last_period_end_ > begin + kSameTime) {
      inverse_dynamics_here();
      out_.effort.row(last_) += ((std::min(end, last_period_end_) - begin) / last_span_) * effort_.transpose();
    }
  }
  // Integrates to time t (>= the current one) and records row k there.
  void record(int k, double t) {
    const int n = static_cast<int>(std::ceil((t - t_) / kSetPointStep - 1e-9));
    for (int i = 0; i < n; ++i) rk4_.step(model_, q_, v_, u_, (t - t_) / n);
    t_ = t;
    inverse_dynamics_here();
    for (int a = 0; a < model_.na(); ++a) {
      const int j = model_.actuated[a];
      out_.position(k, a) = q_[j];
      out_.velocity(k, a) = v_[j];
      out_.acceleration(k, a) = ddq_[j];
    }
    last_ = k;
    last_period_end_ = std::min(t + 1 / out_.rate, duration_);
    last_span_ = last_period_end_ - t;
    const double share = last_span_ > kSameTime ? (std::min(end_, last_period_end_) - t) / last_span_ : 1.0;
    out_.effort.row(k) = share * effort_.transpose();
  }

 private:
  void inverse_dynamics_here() {
    ddq_ = forward_dynamics(model_, q_, v_, u_, rk4_.dynamics);
    effort_ = inverse_dynamics(model_, q_, v_, ddq_, rk4_.dynamics);
  }

  const Model& model_;
  SetPoints& out_;
  ProjectedRk4 rk4_;
  VecX q_, v_, u_, ddq_, effort_;
  double duration_, t_ = 0.0, end_ = 0.0;
  int last_ = -1;  // the last row recorded, its period's end and length
  double last_period_end_ = 0.0, last_span_ = 0.0;
};

SetPoints empty_set_points(const Model& model, const Trajectory& plan, double rate) {
  if (!(rate >= kMinSetPointRate && rate <= kMaxSetPointRate))
    throw InputError("", 0, "rate", fmt::format("must be in [{:g}, {:g}] Hz", kMinSetPointRate, kMaxSetPointRate));
  const double rows = std::floor(plan.duration() * rate + 1e-9) + 1;
  if (rows > kMaxSetPoints)
    throw InputError(
        "", 0, "rate",
        fmt::format("{:g} Hz over the plan's {:.4g} s gives {:.3g} set-points, more than the {:.0e} allowed", rate,
                    plan.duration(), rows, kMaxSetPoints));
  const int n = static_cast<int>(rows), na = model.na();
  SetPoints out{model.name, model.actuated_names(), rate, VecX(n), MatX(n, na), MatX(n, na), MatX(n, na), MatX(n, na)};
  for (int k = 0; k < n; ++k) out.t[k] = k / rate;
  return out;
}

}  // namespace

SetPoints resample(const Model& model, const Trajectory& plan, double rate) {
  require_trajectory_of(model, plan);
  if (plan.samples.size() < 2) throw InputError(source_name(plan), 0, "samples", "needs at least two samples");
  SetPoints out = empty_set_points(model, plan, rate);
  Resampler walk(model, out, plan.duration());
  const double t0 = plan.samples.front().t;
  int k = 0;
  std::size_t i = 0;
  walk.start_interval(plan.samples.front(), 0.0, 0.0);  // a plan of no duration: its first state
  try {
    for (; i + 1 < plan.samples.size(); ++i) {
      const double begin = plan.samples[i].t - t0, end = plan.samples[i + 1].t - t0;
      if (end - begin <= 1e-12) continue;  // the junction's zero-length interval
      walk.start_interval(plan.samples[i], begin, end);
      // A row on a switch takes the new action, also where the sample's time
      // is a sum of steps a few ulps away from k / rate.
      for (; k < out.size() && out.t[k] < end - kSameTime; ++k) walk.record(k, out.t[k]);
    }
    // The motion's end, when it falls on the grid, ends the last interval.
    for (; k < out.size(); ++k) walk.record(k, out.t[k]);
  } catch (const NumericalError& e) {
    throw InputError(source_name(plan), 0, "samples",
                     fmt::format("sample {}: the motion cannot be re-simulated: {}", i, e.what()));
  }
  return out;
}

}  // namespace kinoatlas
