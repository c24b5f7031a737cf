#include <kinoatlas/core/error.hpp>
#include <kinoatlas/manifold/manifold.hpp>

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace kinoatlas {

ManifoldData::ManifoldData(const StateManifold& manifold)
    : dynamics(manifold.model()),
      q(VecX::Zero(manifold.model().nq())),
      v(VecX::Zero(manifold.model().nq())),
      f(VecX::Zero(manifold.equations())),
      f_x(MatX::Zero(manifold.equations(), manifold.ambient_dim())),
      dx(VecX::Zero(manifold.ambient_dim())) {}

StateManifold::StateManifold(const Model& model, SingularityAvoidance avoidance)
    : model_(&model), avoidance_(avoidance) {
  if (avoidance_.enabled && !(avoidance_.margin > 0.0))
    throw std::invalid_argument("singularity margin must be positive");
  const int nq = model.nq();
  const double two_pi = 2.0 * std::numbers::pi;
  scale_ = VecX::Ones(ambient_dim());
  for (int i = 0; i < nq; ++i) {
    const Joint& j = model.joints[i];
    if (j.type == JointType::prismatic && j.lower && j.upper) scale_[i] = two_pi / (*j.upper - *j.lower);
    scale_[nq + i] = two_pi / (2.0 * j.velocity_limit);
  }
  if (has_b()) scale_[2 * nq] = two_pi * avoidance_.margin / 2.0;
}

VecX StateManifold::compose(const VecX& q, const VecX& v, double b) const {
  VecX x(ambient_dim());
  compose(q, v, b, x);
  return x;
}

void StateManifold::compose(const VecX& q, const VecX& v, double b, VecX& x) const {
  const int nq = model_->nq();
  x.head(nq) = q;
  x.segment(nq, nq) = v;
  if (has_b()) x[2 * nq] = b;
}

double StateManifold::b_of(const VecX& q, DynamicsData& data) const {
  const double det = singularity_function(*model_, q, data);
  if (det == 0.0) throw NumericalError("configuration is exactly at a forward singularity");
  return 1.0 / det;
}

void StateManifold::residual(const VecX& x, ManifoldData& data) const {
  const int nq = model_->nq(), ne = model_->ne();
  data.q = x.head(nq);
  data.v = x.segment(nq, nq);
  if (ne > 0) {
    ClosureData& c = data.dynamics.closure;
    compute_closure(*model_, data.q, nullptr, ClosureOrder::jacobian, c);
    data.f.head(ne) = c.phi;
    data.f.segment(ne, ne).noalias() = c.phi_q * data.v;
  }
  if (has_b()) data.f[2 * ne] = b(x) * singularity_function_from_closure(*model_, data.dynamics) - 1.0;
}

void StateManifold::jacobian(const VecX& x, ManifoldData& data) const {
  const int nq = model_->nq(), ne = model_->ne();
  data.q = x.head(nq);
  data.v = x.segment(nq, nq);
  data.f_x.setZero();
  // singularity_gradient also leaves Phi, Phi_q and Phi_qq in the closure data.
  const double det = singularity_gradient(*model_, data.q, data.dynamics);
  if (ne > 0) {
    const ClosureData& c = data.dynamics.closure;
    data.f.head(ne) = c.phi;
    data.f.segment(ne, ne).noalias() = c.phi_q * data.v;
    data.f_x.block(0, 0, ne, nq) = c.phi_q;
    // d(Phi_q v)/dq_k = sum_j v_j d^2 Phi / dq_j dq_k
    for (int j = 0; j < nq; ++j) data.f_x.block(ne, 0, ne, nq) += data.v[j] * c.phi_qq.middleCols(j * nq, nq);
    data.f_x.block(ne, nq, ne, nq) = c.phi_q;
  }
  if (has_b()) {
    const double bx = b(x);
    data.f[2 * ne] = bx * det - 1.0;
    data.f_x.block(2 * ne, 0, 1, nq) = bx * data.dynamics.det_gradient.transpose();
    data.f_x(2 * ne, 2 * nq) = det;
  }
}

void StateManifold::vector_field(const VecX& x, const VecX& u, ManifoldData& data) const {
  const int nq = model_->nq();
  data.q = x.head(nq);
  data.v = x.segment(nq, nq);
  data.dx.head(nq) = data.v;
  // One closure evaluation serves the dynamics and db/dt: with d/dt(Phi_q)
  // (and the dynamics' Phi_r^-1) when b is a coordinate.
  const ClosureOrder order = has_b() ? ClosureOrder::jacobian_rate : ClosureOrder::velocity;
  compute_mass_and_bias(*model_, data.q, data.v, data.dynamics, order);
  data.dx.segment(nq, nq) = solve_forward_dynamics(*model_, u, data.dynamics);
  // Eq. (6) by Jacobi's formula: db/dt = -b d/dt log|det(Phi_r)|.
  if (has_b()) data.dx[2 * nq] = -b(x) * singularity_log_rate(*model_, data.dynamics);
}

void require_outside_margin(const Model& model, const VecX& q, const SingularityAvoidance& avoidance,
                            const StateOrigin& origin) {
  if (!avoidance.enabled) return;
  DynamicsData data(model);
  const double det = singularity_function(model, q, data);
  if (!(std::abs(det) >= avoidance.margin))
    throw InputError(origin.file, origin.line, origin.q_field,
                     fmt::format("the state is inside the singularity margin (|det(Phi_r)| = "
                                 "{:.4g} < {:.4g})",
                                 std::abs(det), avoidance.margin));
}

}  // namespace kinoatlas
