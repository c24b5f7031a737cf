#include <kinoatlas/core/cubic_hermite.hpp>
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/manifold/integrator.hpp>
#include <kinoatlas/model/constraint_projection.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace kinoatlas {

const char* to_string(IntegrationMethod method) {
  switch (method) {
    case IntegrationMethod::trapezoid:
      return "trapezoid";
    case IntegrationMethod::rk4:
      return "rk4";
    case IntegrationMethod::projected_rk4:
      return "projected-rk4";
    case IntegrationMethod::ambient_rk4:
      return "ambient-rk4";
  }
  return "?";
}

bool parse_integration_method(const std::string& name, IntegrationMethod& method) {
  for (IntegrationMethod m : {IntegrationMethod::trapezoid, IntegrationMethod::rk4, IntegrationMethod::projected_rk4,
                              IntegrationMethod::ambient_rk4}) {
    if (name == to_string(m)) {
      method = m;
      return true;
    }
  }
  return false;
}

const char* to_string(StepStatus status) {
  switch (status) {
    case StepStatus::ok:
      return "ok";
    case StepStatus::newton_failed:
      return "chart map psi did not converge";
    case StepStatus::implicit_failed:
      return "implicit trapezoidal step did not converge";
    case StepStatus::singularity_margin:
      return "motion would cross the singularity margin";
    case StepStatus::velocity_limit:
      return "joint velocity limit reached";
    case StepStatus::position_limit:
      return "joint position limit reached";
    case StepStatus::not_finite:
      return "state is not finite";
    case StepStatus::dynamics_failed:
      return "constrained dynamics are singular";
    case StepStatus::atlas_full:
      return "a new chart was needed and the atlas is full (atlas.max_charts)";
    case StepStatus::chart_failed:
      return "no chart could be made at the new state (F_x lost rank)";
    case StepStatus::collision:
      return "a checked pair would come closer than the clearance";
    case StepStatus::inaccurate:
      return "the step's error estimate stayed above the integrator's local_error";
  }
  return "?";
}

LocalIntegrator::LocalIntegrator(Atlas& atlas, IntegratorSettings settings, CollisionChecker* collisions)
    : atlas_(&atlas),
      manifold_(&atlas.manifold()),
      model_(&atlas.manifold().model()),
      settings_(settings),
      collisions_(collisions && collisions->active() ? collisions : nullptr),
      work_(atlas.manifold()),
      end_field_(atlas.manifold()) {
  const int k = manifold_->dim(), nx = manifold_->ambient_dim();
  for (VecX* v : {&y0_, &y1_, &y_stage_, &g0_, &g1_, &residual_, &update_}) *v = VecX::Zero(k);
  for (VecX& v : k_) v = VecX::Zero(nx);  // ambient RK4 needs nx; chart RK4 uses the head
  x_stage_ = VecX::Zero(nx);
  x_next_ = VecX::Zero(nx);
  x_ambient_ = x_half_ = VecX::Zero(nx);
  q_next_ = v_next_ = VecX::Zero(model_->nq());
  x_start_ = VecX::Zero(nx);
  end_x_ = VecX::Zero(nx);
  end_u_ = VecX::Zero(model_->na());
  probe_x_ = VecX::Zero(0);
  probe_q_ = probe_v_ = VecX::Zero(model_->nq());
  jacobian_ = MatX::Zero(k, k);
  jacobian_lu_ = Eigen::PartialPivLU<MatX>(k);
}

StepStatus state_limits(const StateManifold& manifold, Eigen::Ref<const VecX> x) {
  if (!x.allFinite()) return StepStatus::not_finite;
  const Model& model = manifold.model();
  const int nq = model.nq();
  for (int i = 0; i < nq; ++i) {
    const Joint& j = model.joints[i];
    if (std::abs(x[nq + i]) > j.velocity_limit) return StepStatus::velocity_limit;
    if ((j.lower && x[i] < *j.lower) || (j.upper && x[i] > *j.upper)) return StepStatus::position_limit;
  }
  if (!manifold.within_margin(x)) return StepStatus::singularity_margin;
  return StepStatus::ok;
}

StepStatus state_limits_between(const StateManifold& manifold, const VecX& x0, const VecX& x1, const VecX& dx0,
                                const VecX& dx1, double h) {
  const Model& model = manifold.model();
  const int nq = model.nq();
  const auto range = [&](int i) { return cubic_hermite_range(x0[i], x1[i], dx0[i], dx1[i], h); };
  for (int i = 0; i < nq; ++i) {
    const Joint& j = model.joints[i];
    const ValueRange v = range(nq + i);
    if (std::max(-v.min, v.max) > j.velocity_limit) return StepStatus::velocity_limit;
    if (!j.lower && !j.upper) continue;
    const ValueRange q = range(i);
    if ((j.lower && q.min < *j.lower) || (j.upper && q.max > *j.upper)) return StepStatus::position_limit;
  }
  if (manifold.has_b()) {
    // b keeps its sign over a step (psi fails across det = 0), so its
    // largest magnitude is at one end of its range.
    const ValueRange b = range(manifold.ambient_dim() - 1);
    if (!manifold.b_within_margin(b.min) || !manifold.b_within_margin(b.max)) return StepStatus::singularity_margin;
  }
  return StepStatus::ok;
}

void LocalIntegrator::field_at_end(const VecX& u) {
  end_valid_ = false;
  manifold_->vector_field(x_next_, u, end_field_);
  end_x_ = x_next_;
  end_u_ = u;
  end_valid_ = true;
}

StepStatus LocalIntegrator::limits_between(const VecX& u, double h) {
  if (!(end_valid_ && end_x_ == x_next_ && end_u_ == u)) field_at_end(u);  // not yet by the error control
  return state_limits_between(*manifold_, x_start_, x_next_, dx_start_, end_field_.dx, h);
}

StepStatus LocalIntegrator::check_limits(const VecX& x) const { return state_limits(*manifold_, x); }

void LocalIntegrator::probe(const VecX& x, double& distance, double& speed) {
  if (probe_x_.size() != x.size() || probe_x_ != x) {
    const int nq = model_->nq();
    probe_q_ = x.head(nq);
    probe_v_ = x.segment(nq, nq);
    probe_distance_ = collisions_->distance(probe_q_).distance;
    probe_speed_ = collisions_->approach_speed(probe_q_, probe_v_);
    probe_x_ = x;
  }
  distance = probe_distance_;
  speed = probe_speed_;
}

double LocalIntegrator::sweep_step(const VecX& x) {
  if (!collisions_) return std::numeric_limits<double>::infinity();
  double d = 0.0, s = 0.0;
  probe(x, d, s);
  return s > 0.0 ? kSweepShare * (d - collisions_->clearance()) / s : std::numeric_limits<double>::infinity();
}

bool LocalIntegrator::sweep_clear(const VecX& x0, const VecX& x1, double h) {
  if (!collisions_) return true;
  double d0 = 0.0, s0 = 0.0, d1 = 0.0, s1 = 0.0;
  probe(x0, d0, s0);
  probe(x1, d1, s1);
  return sweep_keeps_clearance(d0, s0, d1, s1, h, collisions_->clearance());
}

bool LocalIntegrator::chart_field(const Chart& c, const VecX& y, const VecX& u, VecX& g_y, const VecX& near) {
  if (!c.psi(*manifold_, y, x_stage_, work_, atlas_->settings().newton, &near)) return false;
  manifold_->vector_field(x_stage_, u, work_.manifold);
  g_y.noalias() = c.to_chart() * work_.manifold.dx;
  return g_y.allFinite();
}

void LocalIntegrator::ambient_rk4(const VecX& x, const VecX& u, double h, VecX& end) {
  static constexpr double weight[3] = {0.5, 0.5, 1.0};
  k_[0] = work_.manifold.dx;
  for (int s = 1; s < 4; ++s) {
    x_stage_ = x;
    x_stage_.noalias() += weight[s - 1] * h * k_[s - 1];
    manifold_->vector_field(x_stage_, u, work_.manifold);
    k_[s] = work_.manifold.dx;
  }
  end = x;
  end.noalias() += (h / 6.0) * (k_[0] + 2.0 * k_[1] + 2.0 * k_[2] + k_[3]);
}

StepStatus LocalIntegrator::step_rk4(const Chart& c, const VecX& u, double h) {
  // The stages are those of RK4 on dx/dt = g(x, u) in the ambient space, so
  // their states are off X by O(h^2) and need no psi: g extends smoothly off
  // X, whose every equation the flow conserves, so the step keeps order 4.
  // Its end is expressed in the chart, y1 = phi(x0 + h/6 sum k_i), and
  // mapped back onto X by psi, starting from that ambient point itself:
  // phi maps it onto y1 exactly, and it is off X by about the step's local
  // error (1-4 chord iterations on the throw).
  ambient_rk4(x_start_, u, h, x_ambient_);
  c.phi(x_ambient_, y1_);
  if (!c.psi(*manifold_, y1_, x_next_, work_, atlas_->settings().newton, &x_ambient_)) return StepStatus::newton_failed;
  return StepStatus::ok;
}

StepStatus LocalIntegrator::step_trapezoid(const Chart& c, const VecX& u, double h) {
  const int k = manifold_->dim();
  g0_.noalias() = c.to_chart() * work_.manifold.dx;
  // Predictor: explicit Euler.
  y1_ = y0_;
  y1_.noalias() += h * g0_;
  if (!chart_field(c, y1_, u, g1_, x_start_)) return StepStatus::newton_failed;
  // Newton on r(y1) = y1 - y0 - h/2 (G(y0) + G(y1)). The Jacobian
  // I - h/2 dG/dy comes from forward differences and is kept for a few
  // iterations (chord method), refreshed when convergence is slow.
  const double delta = 1e-7;
  double previous = std::numeric_limits<double>::infinity();
  for (int it = 0; it < settings_.implicit_iterations; ++it) {
    if (it == 0 || it % 4 == 0) {
      for (int i = 0; i < k; ++i) {
        y_stage_ = y1_;
        y_stage_[i] += delta;
        if (!chart_field(c, y_stage_, u, update_, x_start_)) return StepStatus::newton_failed;
        jacobian_.col(i) = -(0.5 * h / delta) * (update_ - g1_);
        jacobian_(i, i) += 1.0;
      }
      jacobian_lu_.compute(jacobian_);
    }
    residual_ = y1_ - y0_;
    residual_.noalias() -= (0.5 * h) * (g0_ + g1_);
    update_.noalias() = jacobian_lu_.solve(residual_);
    y1_ -= update_;
    if (!chart_field(c, y1_, u, g1_, x_start_)) return StepStatus::newton_failed;
    const double size = update_.norm();
    if (size <= settings_.implicit_tolerance * (1.0 + y1_.norm())) {
      x_next_ = x_stage_;  // psi(y1), from the last field evaluation
      return StepStatus::ok;
    }
    if (!(size < previous)) return StepStatus::implicit_failed;  // diverging
    previous = size;
  }
  return StepStatus::implicit_failed;
}

StepStatus LocalIntegrator::step_ambient(ManifoldState& state, const VecX& u, double h) {
  ambient_rk4(state.x, u, h, x_next_);
  const StepStatus limits = check_limits(x_next_);
  if (limits != StepStatus::ok) return limits;
  if (!sweep_clear(state.x, x_next_, h)) return StepStatus::collision;
  state.x = x_next_;
  return StepStatus::ok;
}

StepStatus LocalIntegrator::step_projected(const VecX& x, const VecX& u, double h) {
  ambient_rk4(x, u, h, x_ambient_);
  x_next_ = x_ambient_;
  const int nq = model_->nq();
  q_next_ = x_next_.head(nq);
  v_next_ = x_next_.segment(nq, nq);
  DynamicsData& dynamics = work_.manifold.dynamics;
  project_state(*model_, q_next_, v_next_, dynamics.closure);  // throws when it cannot
  x_next_.head(nq) = q_next_;
  x_next_.segment(nq, nq) = v_next_;
  if (manifold_->has_b()) {
    const double det = singularity_function_from_closure(*model_, dynamics);  // the closure is at q_next_
    if (det == 0.0) return StepStatus::singularity_margin;
    const double b = 1.0 / det;
    // b det = 1 has one sheet per sign of det: a step that lands on the other
    // one jumped over the singularity.
    if (!(b * manifold_->b(x) > 0.0)) return StepStatus::singularity_margin;
    x_next_[manifold_->ambient_dim() - 1] = b;
  }
  return StepStatus::ok;
}

StepStatus LocalIntegrator::step(ManifoldState& state, const VecX& u, double h) {
  try {
    manifold_->vector_field(state.x, u, work_.manifold);
  } catch (const NumericalError&) {
    return StepStatus::dynamics_failed;
  }
  return advance(state, u, h);
}

// Why a chart could not be made: the atlas is full, or F_x lost rank.
StepStatus LocalIntegrator::chart_failure() const {
  return atlas_->size() >= atlas_->settings().max_charts ? StepStatus::atlas_full : StepStatus::chart_failed;
}

StepStatus LocalIntegrator::advance(ManifoldState& state, const VecX& u, double h) {
  if (settings_.method == IntegrationMethod::ambient_rk4) {
    try {
      return step_ambient(state, u, h);
    } catch (const NumericalError&) {
      return StepStatus::dynamics_failed;
    }
  }
  if (state.chart < 0) {
    try {
      state.chart = atlas_->add_chart(state.x, work_);
    } catch (const NumericalError&) {
      return chart_failure();
    }
  }
  try {
    const Chart& c = atlas_->chart(state.chart);
    x_start_ = state.x;
    dx_start_ = work_.manifold.dx;
    c.phi(state.x, y0_);
    const double b_rate = manifold_->has_b() ? work_.manifold.dx[manifold_->ambient_dim() - 1] : 0.0;
    const StepStatus status = settings_.method == IntegrationMethod::rk4         ? step_rk4(c, u, h)
                              : settings_.method == IntegrationMethod::trapezoid ? step_trapezoid(c, u, h)
                                                                                 : step_projected(state.x, u, h);
    // A step that would cross det(Phi_r) = 0 has no solution on X, so psi
    // fails; when b is heading past its bound that is the margin speaking.
    if (status == StepStatus::newton_failed && !manifold_->b_within_margin(manifold_->b(state.x) + h * b_rate))
      return StepStatus::singularity_margin;
    if (status != StepStatus::ok) return status;
    const StepStatus limits = check_limits(x_next_);
    if (limits != StepStatus::ok) return limits;
    if (settings_.method != IntegrationMethod::trapezoid && !accurate(u, h)) return StepStatus::inaccurate;
    const StepStatus between = limits_between(u, h);
    if (between != StepStatus::ok) return between;
    if (!sweep_clear(state.x, x_next_, h)) return StepStatus::collision;
  } catch (const NumericalError&) {
    return StepStatus::dynamics_failed;  // at a stage of the step
  }
  // The chart to continue in, before anything is committed: a refused step
  // leaves the state as it was.
  int chart = state.chart;
  if (!atlas_->covers(chart, x_next_, y1_)) {
    try {
      chart = atlas_->switch_chart(chart, x_next_, work_);
    } catch (const NumericalError&) {
      return chart_failure();
    }
  }
  state.x = x_next_;
  state.chart = chart;
  return StepStatus::ok;
}

bool LocalIntegrator::accurate(const VecX& u, double h) {
  if (!(settings_.local_error > 0.0)) return true;
  field_at_end(u);
  const double error =
      (std::abs(h) / 6.0) * manifold_->scale().cwiseProduct(end_field_.dx - k_[3]).cwiseAbs().maxCoeff();
  if (error > settings_.local_error) return false;
  if (error <= kConfirmedEstimate * settings_.local_error) return true;
  return doubling_error(u, h) <= settings_.local_error;
}

double LocalIntegrator::doubling_error(const VecX& u, double h) {
  // Two ambient steps of h/2 from the step's start against the one of h
  // (x_ambient_, before psi or the projection): their difference is 15/16
  // of the one step's error to leading order.
  work_.manifold.dx = k_[0];  // g(x_start_, u)
  ambient_rk4(x_start_, u, 0.5 * h, x_half_);
  manifold_->vector_field(x_half_, u, work_.manifold);
  ambient_rk4(x_half_, u, 0.5 * h, x_half_);
  return (16.0 / 15.0) * manifold_->scale().cwiseProduct(x_half_ - x_ambient_).cwiseAbs().maxCoeff();
}

double LocalIntegrator::step_length(const VecX& x, const VecX& u) {
  double h = settings_.step;
  if (end_valid_ && x == end_x_ && u == end_u_)
    work_.manifold = end_field_;  // computed by the error control at the last step's end
  else
    manifold_->vector_field(x, u, work_.manifold);  // also the step's first stage
  if (settings_.max_rotation > 0.0) {
    // The fastest-moving scaled coordinate (angles, rates, b) sets the step.
    double speed = manifold_->scale().cwiseProduct(work_.manifold.dx).cwiseAbs().maxCoeff();
    if (!manifold_->has_b() && model_->ne() > 0) {
      // Without b in the state the motion near a singularity changes faster
      // than its rates show. Bound the step by the rate b = 1/det(Phi_r)
      // would have, as with avoidance, but saturated inside the margin so
      // that a crossing of det = 0 takes finitely many steps.
      const double margin = manifold_->avoidance().margin;
      const double det = singularity_gradient(*model_, work_.manifold.q, work_.manifold.dynamics);
      const double det_rate = work_.manifold.dynamics.det_gradient.dot(work_.manifold.v);
      const double b_scale = std::numbers::pi * margin;  // as StateManifold::scale() for b
      speed = std::max(speed, b_scale * std::abs(det_rate) / std::max(det * det, margin * margin));
    }
    if (speed * h > settings_.max_rotation) h = settings_.max_rotation / speed;
  }
  return h;
}

StepStatus LocalIntegrator::integrate(ManifoldState& state, const VecX& u, double duration, double& elapsed,
                                      const std::function<void(double, const ManifoldState&)>& on_step) {
  return integrate_while(state, u, duration, elapsed, [&](double t, const ManifoldState& s) {
    if (on_step) on_step(t, s);
    return true;
  });
}

StepStatus LocalIntegrator::integrate_while(ManifoldState& state, const VecX& u, double duration, double& elapsed,
                                            const std::function<bool(double, const ManifoldState&)>& go_on) {
  elapsed = 0.0;
  const double direction = duration < 0 ? -1.0 : 1.0;
  const double total = std::abs(duration);
  // Times are summed exactly as a later call summing the same steps would,
  // and a remainder below this is rounding, not a step.
  constexpr double kTimeEpsilon = 1e-9;
  double done = 0.0;
  while (total - done > kTimeEpsilon) {
    double h = 0.0;
    try {
      h = step_length(state.x, u);
    } catch (const NumericalError&) {
      return StepStatus::dynamics_failed;
    }
    const double sweep = sweep_step(state.x);
    if (sweep < kMinSweepStep) return StepStatus::collision;
    h = std::min(h, sweep);
    if (done + h > total - kTimeEpsilon) h = total - done;
    StepStatus status = advance(state, u, direction * h);
    // Halving keeps the step sequence a function of the states alone.
    while (status == StepStatus::inaccurate && h > 2.0 * kMinErrorStep) {
      h *= 0.5;
      status = step(state, u, direction * h);  // anew: the stages overwrote the first one
    }
    if (status != StepStatus::ok) return status;
    done += h;
    elapsed = direction * done;
    if (!go_on(elapsed, state)) break;
  }
  return StepStatus::ok;
}

}  // namespace kinoatlas
