#pragma once
// Loop-closure equations Phi(q) = 0 and their derivatives.
//
// Each loop contributes three rows: the (x, y) position reached by walking
// the loop from the origin of its first link, in that link's frame, and the
// net rotation about the axis of the loop's first joint, wrapped to
// (-pi, pi] (smooth wherever the loop nearly closes). For the reference
// five-bar this is exactly the (x closure, y closure, angle sum) of
// shared/reference/five_bar_throw.md, so det(Phi_r) = -L3 L4 sin(q3).

#include <kinoatlas/model/kinematics.hpp>

namespace kinoatlas {

struct ClosureData {
  explicit ClosureData(const Model& model);

  VecX phi;              // Phi(q), ne
  MatX phi_q;            // dPhi/dq, ne x nq
  VecX phi_q_rate_v;     // d/dt(Phi_q) v, ne (the acceleration's velocity term)
  MatX phi_qq;           // d^2 Phi / dq_j dq_k in column j*nq + k, ne x nq^2
  PathKinematics walk;
};

// Which terms compute_closure fills.
enum class ClosureOrder {
  residual,        // phi
  jacobian,        // + phi_q
  velocity,        // + phi_q_rate_v (needs v)
  hessian          // + phi_qq (and phi_q_rate_v when v is given)
};

void compute_closure(const Model& model, const VecX& q, const VecX* v, ClosureOrder order,
                     ClosureData& data);

// Phi_r: the columns of phi_q for the unactuated coordinates, in their order.
void unactuated_columns(const Model& model, const MatX& phi_q, MatX& phi_r);

}  // namespace kinoatlas
