#pragma once
/// @file
/// Distances between a mechanism's links and the obstacles of its work cell,
/// on FCL (docs/COLLISIONS.md).
///
/// One FCL object per shape; a configuration moves the link shapes by the
/// link frames of forward kinematics, a dynamic AABB tree (FCL's broadphase)
/// finds the candidate pairs, and FCL's exact GJK distance measures them.
/// A checker holds mutable FCL state: one per thread, like a data struct.

#include <kinoatlas/collision/work_cell.hpp>

#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace kinoatlas {

struct Clearance {
  /// Least distance over the checked pairs, m; 0 when two shapes overlap
  /// (FCL gives no penetration depth), +infinity when nothing is checked.
  double distance = std::numeric_limits<double>::infinity();
  EntityPair pair{-1, -1};  ///< the closest pair
};

class CollisionChecker {
 public:
  CollisionChecker(const Model& model, const std::vector<Obstacle>& obstacles, const CollisionSettings& settings);
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;
  /// Keeps pointers to model and obstacles: temporaries would dangle.
  CollisionChecker(Model&&, const std::vector<Obstacle>&, const CollisionSettings&) = delete;

  bool active() const;       ///< any pair to check
  double clearance() const;  ///< the required least distance
  const std::vector<EntityPair>& pairs() const;

  /// The least distance over the checked pairs at configuration q.
  Clearance distance(const VecX& q);
  /// A bound on how fast any checked pair's distance can change at (q, v),
  /// m/s: over the pairs, the sum of the fastest point speeds of the two
  /// entities (|origin velocity| + |angular rate| * reach of the shapes).
  double approach_speed(const VecX& q, const VecX& v);

  /// For an optimizer's clearance constraints: the distance of each listed
  /// pair (indices into pairs()) at q, the least over the two entities'
  /// shapes, into `distances`; with `gradients` (pairs x nq), each one's
  /// derivative in q at its closest shapes' witness points p_a, p_b:
  /// n . (J_a(p_a) - J_b(p_b)), n = (p_a - p_b) / |p_a - p_b|, exact where
  /// the witness points are unique (separated convex shapes). Where two
  /// shapes overlap the distance is 0 and its gradient that of their
  /// centres' distance, so that it still points apart.
  void pair_distances(const VecX& q, const std::vector<int>& pairs, Eigen::Ref<VecX> distances, MatX* gradients);

  /// "link 'link3' and obstacle 'shelf'".
  std::string pair_label(const EntityPair& pair) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Whether the motion between two states h seconds apart (distances d0, d1,
/// approach-speed bounds s0, s1) keeps `clearance`: at any time t in between
/// the distance is at least d0 - s t and d1 - s (h - t) with s bounding the
/// approach speed over the step, so at least (d0 + d1 - s h) / 2. The step's
/// s is max(s0, s1) (exact to first order in h).
inline bool sweep_keeps_clearance(double d0, double s0, double d1, double s1, double h, double clearance) {
  const double s = s0 > s1 ? s0 : s1;
  return d1 >= clearance && 0.5 * (d0 + d1 - s * (h < 0 ? -h : h)) >= clearance;
}

}  // namespace kinoatlas
