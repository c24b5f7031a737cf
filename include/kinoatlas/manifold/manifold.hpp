#pragma once
/// @file
/// The singularity-free state space of the paper (Section 2):
///
///   X = { x = (q, v, b) : Phi(q) = 0,  Phi_q v = 0,  b det(Phi_r(q)) = 1 }   (Eq. 3-4)
///
/// a smooth manifold of dimension 2 d_C on which every forward singularity
/// (det(Phi_r) = 0) is removed, and the vector field g(x, u) of Eq. (7)
/// that the dynamics define on it. With singularity avoidance off, x = (q, v)
/// and the last equation and coordinate are dropped, so both formulations
/// run through the same code.

#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/model/state_input.hpp>

#include <cmath>

namespace kinoatlas {

struct SingularityAvoidance {
  bool enabled = true;
  /// Keep |det(Phi_r)| >= margin, i.e. |b| <= 1 / margin. For the reference
  /// five-bar, 0.054 = 0.81 / 15 keeps |sin(q3)| >= 1/15.
  double margin = 0.054;
};

class StateManifold;

/// Workspace of the manifold's functions (results land here).
struct ManifoldData {
  explicit ManifoldData(const StateManifold& manifold);
  DynamicsData dynamics;
  VecX q, v;  ///< scratch copies of x's parts
  VecX f;     ///< F(x)
  MatX f_x;   ///< F_x
  VecX dx;    ///< g(x, u)
};

class StateManifold {
 public:
  StateManifold(const Model& model, SingularityAvoidance avoidance);
  /// Keeps a pointer to the model: a temporary would dangle.
  StateManifold(Model&&, SingularityAvoidance) = delete;

  const Model& model() const { return *model_; }
  const SingularityAvoidance& avoidance() const { return avoidance_; }
  bool has_b() const { return avoidance_.enabled; }

  int ambient_dim() const { return 2 * model_->nq() + (has_b() ? 1 : 0); }  // n_x
  int equations() const { return 2 * model_->ne() + (has_b() ? 1 : 0); }    // rows of F
  int dim() const { return ambient_dim() - equations(); }                   // 2 d_C

  /// x = (q, v[, b]) from parts, and back.
  VecX compose(const VecX& q, const VecX& v, double b = 0.0) const;
  void compose(const VecX& q, const VecX& v, double b, VecX& x) const;  ///< into x (ambient_dim)
  auto q(const VecX& x) const { return x.head(model_->nq()); }
  auto v(const VecX& x) const { return x.segment(model_->nq(), model_->nq()); }
  /// (A Ref, so that a block or a Ref of a state is read in place.)
  double b(Eigen::Ref<const VecX> x) const { return has_b() ? x[2 * model_->nq()] : 0.0; }

  /// The b of a configuration, 1 / det(Phi_r(q)) (throws NumericalError at a
  /// singularity).
  double b_of(const VecX& q, DynamicsData& data) const;
  /// The state x of a (q, v) on the constraint manifold: with b = b_of(q)
  /// when avoidance is on.
  VecX state_of(const VecX& q, const VecX& v, DynamicsData& data) const {
    return compose(q, v, has_b() ? b_of(q, data) : 0.0);
  }

  /// F(x) (Eq. 4) into data.f; with its Jacobian F_x (Eq. 8) into data.f_x.
  void residual(const VecX& x, ManifoldData& data) const;
  void jacobian(const VecX& x, ManifoldData& data) const;

  /// g(x, u) (Eq. 7) into data.dx: dq = v, dv = f(q, v, u),
  /// db = -(b / det(Phi_r)) d/dt det(Phi_r). Throws NumericalError when the
  /// dynamics are singular.
  void vector_field(const VecX& x, const VecX& u, ManifoldData& data) const;

  /// Per-coordinate scale of the state, the units in which charts and the
  /// planner metric measure distance: angles in radians, a joint rate by
  /// 2 pi / (its velocity range), a slide by 2 pi / (its position range) when
  /// limited, and b by 2 pi / (its range 2 / margin). As in the reference
  /// metric, a unit of every scaled coordinate is worth about the same.
  const VecX& scale() const { return scale_; }

  /// Whether b stays within the margin's bound |b| <= 1 / margin.
  bool within_margin(Eigen::Ref<const VecX> x) const { return b_within_margin(b(x)); }
  bool b_within_margin(double b) const { return !has_b() || std::abs(b) * avoidance_.margin <= 1.0; }

 private:
  const Model* model_;
  SingularityAvoidance avoidance_;
  VecX scale_;
};

/// Throws InputError (naming `origin.q_field`) when avoidance is on and q is at
/// or inside the singularity margin, |det(Phi_r(q))| < margin.
void require_outside_margin(const Model& model, const VecX& q, const SingularityAvoidance& avoidance,
                            const StateOrigin& origin);

}  // namespace kinoatlas
