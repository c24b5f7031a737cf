#pragma once
/// @file
/// Constrained Lagrangian dynamics of a closed-chain mechanism.
///
///   M(q) ddq + h(q, v) + Phi_q^T lambda = B u,     Phi_q ddq = -d/dt(Phi_q) v
///
/// with h = (velocity products) - (gravity forces) + C v, C the diagonal of
/// joint dampings and B the selection of the actuated coordinates. Because
/// every link pose follows a spanning tree of the joints, the coordinates of
/// the joints the tree does not use do not enter M; the constraints make the
/// system well posed wherever Phi_q has full rank.

#include <kinoatlas/model/closure.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace kinoatlas {

struct DynamicsData {
  explicit DynamicsData(const Model& model);

  /// Its walk scratch serves the bodies' walks too, so that a loop's walk
  /// reuses the rotations of the bodies' (PathKinematics).
  ClosureData closure;
  SpatialPathKinematics spatial_body_walk;  ///< spatial models
  MatX mass;                                ///< M(q), nq x nq
  VecX bias;                                ///< h(q, v), nq
  VecX ddq;                                 ///< result of forward_dynamics
  VecX lambda;                              ///< constraint multipliers, ne
  VecX u;                                   ///< result of inverse_dynamics, na

  /// Scratch of the partitioned solve (solve_forward_dynamics): v = T v_a,
  /// ddq = T ddq_a + offset, with T's unactuated rows G = -Phi_r^-1 Phi_a.
  MatX tangent, phi_a, tangent_rows, mass_tangent, reduced_mass;
  VecX offset, offset_rows, force, reduced_force;
  Eigen::LLT<MatX> reduced_llt;

  /// Scratch.
  MatX kkt;
  VecX kkt_rhs, kkt_solution;
  Eigen::PartialPivLU<MatX> kkt_lu;
  MatX actuation_system;  ///< [B  -Phi_q^T] of inverse dynamics
  Eigen::PartialPivLU<MatX> actuation_lu;
  MatX phi_r;
  Eigen::PartialPivLU<MatX> phi_r_lu;
  MatX phi_r_inverse;
  /// phi_r_inverse and its determinant belong to the closure now in `closure`
  /// (set where Phi_r is inverted, cleared by compute_mass_and_bias).
  bool phi_r_inverted = false;
  double phi_r_det = 0.0;
  VecX det_gradient;         ///< result of singularity_gradient
  bool partitioned = false;  ///< whether the last solve_forward_dynamics was the partitioned one
  MatX actuation_map;        ///< result of forward_dynamics_actuation_map, nq x na
  MatX reduced_inverse, kkt_actuation, kkt_actuation_solution;  ///< its scratch
};

/// M(q) and h(q, v) into data.mass and data.bias; also leaves Phi, Phi_q and
/// d/dt(Phi_q) v (and d/dt(Phi_q) with ClosureOrder::jacobian_rate, Phi_qq
/// with ClosureOrder::hessian) in data.closure.
void compute_mass_and_bias(const Model& model, const VecX& q, const VecX& v, DynamicsData& data,
                           ClosureOrder closure_order = ClosureOrder::velocity);

/// ddq from the terms compute_mass_and_bias left in `data`, into data.ddq.
/// Where Phi_r is well conditioned (its reciprocal condition number, in the
/// 1-norm, at least kPartitionedRcond: every state the planner keeps outside
/// a singularity margin) by coordinate partitioning, an na x na positive
/// definite system; elsewhere by the (nq + ne)-square KKT system, which
/// stays well posed at a forward singularity.
const VecX& solve_forward_dynamics(const Model& model, const VecX& u, DynamicsData& data);
inline constexpr double kPartitionedRcond = 1e-6;

/// ddq = f(q, v, u) into data.ddq (and lambda). Throws NumericalError when
/// the constrained system is singular (Phi_q rank deficient) or not finite.
const VecX& forward_dynamics(const Model& model, const VecX& q, const VecX& v, const VecX& u, DynamicsData& data);

/// d ddq / du at the state of the last solve_forward_dynamics, from that
/// solve's factorisation, into data.actuation_map (nq x na). ddq is affine
/// in u at a fixed state, so ddq(u') = ddq(u) + map (u' - u) exactly: a
/// change of the forces costs a product, not another forward dynamics.
const MatX& forward_dynamics_actuation_map(const Model& model, DynamicsData& data);

/// The actuator forces u that make (q, v) accelerate by `ddq` (which must
/// satisfy Phi_q ddq = -d/dt(Phi_q) v). Valid where Phi_r is invertible;
/// throws NumericalError at a forward singularity.
const VecX& inverse_dynamics(const Model& model, const VecX& q, const VecX& v, const VecX& ddq, DynamicsData& data);

double kinetic_energy(const Model& model, const VecX& q, const VecX& v, DynamicsData& data);
/// V = -sum m g . x_com (zero at the base origin).
double potential_energy(const Model& model, const VecX& q, DynamicsData& data);

/// det(Phi_r(q)), the forward-singularity function (1 for a model without loops).
double singularity_function(const Model& model, const VecX& q, DynamicsData& data);
/// The same from the Phi_q already in data.closure.
double singularity_function_from_closure(const Model& model, DynamicsData& data);
/// det(Phi_r) and, in data.det_gradient, its gradient by Jacobi's formula
/// d det / dq_k = det * trace(Phi_r^-1 dPhi_r/dq_k). Needs det != 0.
double singularity_gradient(const Model& model, const VecX& q, DynamicsData& data);
/// The same from the closure terms already in data.closure (ClosureOrder::hessian).
double singularity_gradient_from_closure(const Model& model, DynamicsData& data);
/// d/dt log|det(Phi_r)| = trace(Phi_r^-1 d/dt(Phi_r)) at the state of the
/// last compute_mass_and_bias, from its closure's d/dt(Phi_q)
/// (ClosureOrder::jacobian_rate: planar models); Phi_r's inverse is the one
/// solve_forward_dynamics made, if it made one (det(Phi_r) then in
/// data.phi_r_det); needs det != 0.
double singularity_log_rate(const Model& model, DynamicsData& data);

}  // namespace kinoatlas
