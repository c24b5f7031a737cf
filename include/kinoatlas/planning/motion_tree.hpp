#pragma once
/// @file
/// A tree of states joined by constant-action motions. The start tree grows
/// forward in time; the goal tree grows backward, so an edge of it is the
/// forward motion from the child to its parent.

#include <kinoatlas/manifold/metric.hpp>
#include <kinoatlas/core/nearest_index.hpp>

#include <vector>

namespace kinoatlas {

class MotionTree {
 public:
  /// direction: +1 grows forward in time, -1 backward.
  MotionTree(const StateMetric& metric, int direction, int state_dim, int action_dim);
  MotionTree(StateMetric&&, int, int, int) = delete;  ///< would dangle

  int direction() const { return direction_; }
  int size() const { return static_cast<int>(parent_.size()); }

  /// Adds a node reached from `parent` (-1 for the root) by holding `action`
  /// for `duration` seconds (in the tree's direction). Returns its index.
  int add(const VecX& x, int chart, int parent, const VecX& action, double duration);

  /// The node nearest to `target` in the planner metric, re-ranked from the
  /// k-d tree's Euclidean candidates; in a tree of 10,000 nodes or more the
  /// k-d tree's search is approximate (a node within sqrt 2 of the nearest's
  /// Euclidean distance), so that a query's cost stays low as the tree grows.
  int nearest(Eigen::Ref<const VecX> target) const;

  Eigen::Map<const VecX> state(int node) const;
  Eigen::Map<const VecX> action(int node) const;  ///< of the edge into `node`
  int parent(int node) const { return parent_[node]; }
  /// Whether a child of `node` lies within `distance` of x (planner metric).
  bool has_child_near(int node, const VecX& x, double distance) const;
  /// Whether a child of `node` was reached by exactly `action`.
  bool has_child_with_action(int node, const VecX& action) const;
  int chart(int node) const { return chart_[node]; }
  double duration(int node) const { return duration_[node]; }
  /// Root-to-node indices.
  std::vector<int> branch(int node) const;

 private:
  const StateMetric* metric_;
  int direction_, state_dim_, action_dim_;
  std::vector<double> states_, actions_, duration_;
  std::vector<int> parent_, chart_;
  std::vector<int> first_child_, next_sibling_;  ///< -1: none
  NearestIndex index_;
  mutable VecX embedded_, target_state_;
  mutable std::vector<int> candidates_;
};

}  // namespace kinoatlas
