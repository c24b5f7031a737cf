#include <kinoatlas/planning/motion_tree.hpp>

#include <algorithm>

namespace kinoatlas {

namespace {
// Euclidean candidates re-ranked by the exact metric: the chord embedding
// of angles agrees with wrapped differences to second order, so the true
// nearest node is among the first few.
constexpr int kCandidates = 8;
// A target far from the tree (most are) makes an exact k-d tree search visit
// most of the tree: at 20,000 nodes of the throw at 8 N m its queries took
// half of an iteration, and their cost grew as the tree. Past kExactNodes
// the search is approximate (nanoflann's eps = 1: the node found lies
// within sqrt 2 of the nearest's embedded distance): at 50,000 nodes a query
// costs a third, and the 8 N m throw was solved 1.5x sooner at the median.
// Smaller trees, the plans of the easier tasks among them, stay exact.
constexpr int kExactNodes = 10000;
constexpr double kApproximation = 1.0;
}  // namespace

MotionTree::MotionTree(const StateMetric& metric, int direction, int state_dim, int action_dim)
    : metric_(&metric),
      direction_(direction),
      state_dim_(state_dim),
      action_dim_(action_dim),
      index_(metric.embedding_dim()) {}

int MotionTree::add(const VecX& x, int chart, int parent, const VecX& action, double duration) {
  const int node = size();
  states_.insert(states_.end(), x.data(), x.data() + state_dim_);
  actions_.insert(actions_.end(), action.data(), action.data() + action_dim_);
  duration_.push_back(duration);
  parent_.push_back(parent);
  chart_.push_back(chart);
  first_child_.push_back(-1);
  next_sibling_.push_back(parent >= 0 ? first_child_[parent] : -1);
  if (parent >= 0) first_child_[parent] = node;
  metric_->embed(x, embedded_);
  index_.add(embedded_);
  return node;
}

int MotionTree::nearest(Eigen::Ref<const VecX> target) const {
  metric_->embed(target, embedded_);
  index_.nearest(embedded_.data(), kCandidates, candidates_, size() < kExactNodes ? 0.0 : kApproximation);
  int best = -1;
  double best_distance = 0.0;
  for (int c : candidates_) {
    const double d = metric_->distance(state(c), target);
    if (best < 0 || d < best_distance) best = c, best_distance = d;
  }
  return best;
}

bool MotionTree::has_child_near(int node, const VecX& x, double distance) const {
  for (int c = first_child_[node]; c >= 0; c = next_sibling_[c])
    if (metric_->distance(state(c), x) <= distance) return true;
  return false;
}

bool MotionTree::has_child_with_action(int node, const VecX& action) const {
  for (int c = first_child_[node]; c >= 0; c = next_sibling_[c])
    if (this->action(c) == action) return true;
  return false;
}

Eigen::Map<const VecX> MotionTree::state(int node) const {
  return Eigen::Map<const VecX>(states_.data() + node * state_dim_, state_dim_);
}

Eigen::Map<const VecX> MotionTree::action(int node) const {
  return Eigen::Map<const VecX>(actions_.data() + node * action_dim_, action_dim_);
}

std::vector<int> MotionTree::branch(int node) const {
  std::vector<int> path;
  for (int n = node; n >= 0; n = parent_[n]) path.push_back(n);
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace kinoatlas
