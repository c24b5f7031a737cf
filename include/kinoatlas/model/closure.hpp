#pragma once
/// @file
/// Loop-closure equations Phi(q) = 0 and their derivatives.
///
/// Each loop contributes three rows: the (x, y) position reached by walking
/// the loop from the origin of its first link, in that link's frame, and the
/// net rotation about the axis of the loop's first joint, wrapped to
/// (-pi, pi] (smooth wherever the loop nearly closes). For the reference
/// five-bar this is exactly the (x closure, y closure, angle sum) of
/// docs/REFERENCE_TASKS.md, "The five-bar throw", so det(Phi_r) = -L3 L4 sin(q3).
///
/// In space each loop has six: the position reached (3) and vee(skew(R))
/// of the rotation R reached (3; zero where the loop closes, and with the
/// angular Jacobian there as its derivative). Phi keeps the rows listed in
/// model.closure_rows (model/closure_rows.hpp drops the dependent ones).

#include <kinoatlas/model/kinematics.hpp>
#include <kinoatlas/model/spatial_kinematics.hpp>

#include <Eigen/Cholesky>

namespace kinoatlas {

struct ClosureData {
  explicit ClosureData(const Model& model);

  VecX q, v;          ///< where the last compute_closure was (v: when given), for a model's singularity factor only
  VecX phi;           ///< Phi(q), ne
  MatX phi_q;         ///< dPhi/dq, ne x nq
  VecX phi_q_rate_v;  ///< d/dt(Phi_q) v, ne (the acceleration's velocity term)
  MatX phi_qq;        ///< d^2 Phi / dq_j dq_k in column j*nq + k, ne x nq^2
  MatX phi_q_rate;    ///< d/dt(Phi_q), ne x nq (ClosureOrder::jacobian_rate)
  PathKinematics walk;

  /// Spatial models only (empty otherwise): one loop's six rows before the
  /// dependent ones are dropped, and the walk's Jacobian derivative.
  SpatialPathKinematics spatial_walk;
  Vec6 loop_phi, loop_rate;
  Mat6X loop_jacobian, loop_jacobian_rate, walk_jacobian_rate, loop_hessian, jacobian_derivative;

  /// Scratch of the projections onto Phi = 0 (constraint_projection.hpp):
  /// the Gram matrix Phi_q Phi_q^T and its factors, a right-hand side (ne)
  /// and the minimum-norm correction (nq).
  MatX gram;
  Eigen::LDLT<MatX> gram_ldlt;
  VecX projection_rhs, correction;
};

/// Which terms compute_closure fills.
enum class ClosureOrder {
  residual,       ///< phi
  jacobian,       ///< + phi_q
  velocity,       ///< + phi_q_rate_v (needs v)
  jacobian_rate,  ///< + phi_q_rate (needs v)
  hessian         // + phi_qq (and phi_q_rate_v when v is given)
};

void compute_closure(const Model& model, const VecX& q, const VecX* v, ClosureOrder order, ClosureData& data);

/// All six rows of every loop of a spatial model (6 x loops rows, whatever
/// model.closure_rows keeps) and their Jacobian: what the row choice needs.
void compute_all_spatial_closure_rows(const Model& model, const VecX& q, VecX& phi, MatX& phi_q, ClosureData& data);

/// Phi_r: the columns of phi_q for the unactuated coordinates, in their order.
void unactuated_columns(const Model& model, const MatX& phi_q, MatX& phi_r);

}  // namespace kinoatlas
