#pragma once
/// @file
/// The planner's distance between states, the reference's weighted metric:
///
///   d^2 = sum_i (s_i wrap(dq_i))^2 + sum_i (w_i dv_i)^2
///
/// with revolute angle differences wrapped to (-pi, pi], s_i = 1 for angles
/// (2 pi / range for a limited slide) and w_i = 2 pi / (2 v_max_i): the same
/// scale as StateManifold::scale(). b is not part of the metric: it is a
/// function of q.
///
/// For k-d trees the metric is embedded in a Euclidean space: each revolute
/// angle as (cos, sin) (the chord, equal to the wrapped angle to second
/// order), other coordinates scaled. Nearest-neighbour queries take a few
/// Euclidean candidates and re-rank them by the exact metric.

#include <kinoatlas/manifold/manifold.hpp>

namespace kinoatlas {

class StateMetric {
 public:
  explicit StateMetric(const StateManifold& manifold);
  explicit StateMetric(StateManifold&&) = delete;  ///< would dangle

  /// Distance between the (q, v) parts of two states (x or (q, v) vectors).
  double distance(Eigen::Ref<const VecX> a, Eigen::Ref<const VecX> b) const;
  double distance(const VecX& qa, const VecX& va, const VecX& qb, const VecX& vb) const;

  /// The weighted, wrapped difference a - b (2 nq entries): its norm is the
  /// distance. For least-squares problems in the metric.
  void difference(Eigen::Ref<const VecX> a, Eigen::Ref<const VecX> b, Eigen::Ref<VecX> out) const;

  /// Per-coordinate weights s_i then w_i (2 nq).
  const VecX& weights() const { return weight_; }

  int embedding_dim() const { return embedding_dim_; }
  void embed(Eigen::Ref<const VecX> x, VecX& out) const;

 private:
  double weighted_difference(Eigen::Ref<const VecX> a, Eigen::Ref<const VecX> b, int i) const;

  const Model* model_;
  VecX weight_;  ///< 2 nq: s_i then w_i
  std::vector<bool> wraps_;
  int embedding_dim_ = 0;
};

}  // namespace kinoatlas
