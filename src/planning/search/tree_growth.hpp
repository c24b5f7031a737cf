#pragma once
// One tree's growth: what an extension needs of its own. An atlas (the
// charts its motions pass through), the integrator and the collision
// checker on it, a random stream, the steering and the extension's
// buffers. The search on one thread grows both trees with one grower (one
// atlas, as in the paper); the paired search (planner.threads >= 2) gives
// each tree its own grower, on its own thread (docs/PLANNER.md, "Threads").

#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/core/termination.hpp>
#include <kinoatlas/manifold/atlas.hpp>
#include <kinoatlas/manifold/integrator.hpp>
#include <kinoatlas/manifold/metric.hpp>
#include <kinoatlas/planning/motion_tree.hpp>
#include <kinoatlas/planning/problem.hpp>
#include <kinoatlas/planning/steering.hpp>
#include <kinoatlas/trajectory/trajectory.hpp>

#include "search_monitor.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace kinoatlas::detail {

// The other tree as a tree's targets see it: its root and its newest node;
// in the paired search also a target drawn from its atlas and that atlas'
// chart count, so that targets are drawn from both trees' charts as from
// the one atlas of the alternating search.
struct OtherTree {
  Eigen::Ref<const VecX> root, newest;
  std::span<const VecX> atlas_targets = {};
  int charts = 0;
  std::size_t used = 0;  // of atlas_targets
};

class TreeGrower {
 public:
  TreeGrower(const Problem& problem, const StateManifold& manifold, const StateMetric& metric, std::uint64_t seed);
  TreeGrower(const TreeGrower&) = delete;  // the integrator refers to the atlas
  TreeGrower& operator=(const TreeGrower&) = delete;

  // A chart of this grower's atlas at x (a root's).
  int add_chart(const VecX& x) { return atlas_.add_chart(x, work_); }
  int charts() const { return atlas_.size(); }
  // The work done so far, counted (so the same on every run): 3 per chart
  // map evaluation (psi, once per integration step) and 5 per extension
  // (its steering and nearest-node query). On the throw a step costs about
  // 7.5 us and an extension 12.5 us besides (a fit over 4,754 batches of
  // the paired search; it explains half the batches' variance).
  long work() const { return 3 * integrator_.workspace().psi_calls + 5 * extensions_; }

  // One extension of `tree`: draws a target, extends the nearest node
  // towards it and adds the motion's end. Returns the new node, or -1 when
  // none was added. `termination` is polled at every integration step: an
  // extension of a large model (or among many obstacles) can take longer
  // than the time left; once it says stop, the extension keeps what it has.
  int grow(MotionTree& tree, OtherTree& other, SearchCounts& counts, const Termination& termination);
  // A target drawn from this grower's atlas for the other tree's grower.
  void draw_atlas_target(VecX& target) { target = atlas_.sample_target(rng_); }

  // Appends the samples of the motion into `child` of `tree` (grown by this
  // grower): from its parent for a forward tree; for a backward tree the
  // motion runs from the child to the parent in forward time, so it is
  // re-simulated backward and reversed.
  void append_edge(Trajectory& t, const MotionTree& tree, int child, bool reverse);

 private:
  // The best motion found by one extension.
  struct Motion {
    VecX x;
    int chart = -1;
    VecX u;
    double duration = 0.0;
    double distance = 0.0;  // to the target
  };

  // The steering linearised at node `node` of `tree`, once per node: at low
  // effort limits most extensions start from a node that was extended
  // before (docs/PLANNER.md, "The cost of a node"). False where the
  // dynamics there are singular.
  bool linearise_at(const MotionTree& tree, int node);
  void random_action(VecX& u);
  VecX draw_target(OtherTree& other);
  // The extension's candidate actions into candidate_u_, the ones to
  // simulate first in order_; returns how many to simulate.
  int draw_candidates(const MotionTree& tree, int from, const VecX& target);
  // Simulates the candidates from node `from` and keeps the best motion in
  // `best`; false when none is added. Counts in `repeated` the candidates
  // not simulated because a child of the node was reached by that action.
  bool extend(const MotionTree& tree, int from, const VecX& target, Motion& best, long& repeated,
              const Termination& termination);

  const Problem& problem_;
  const Model& model_;
  const StateManifold& manifold_;
  const StateMetric& metric_;
  Atlas atlas_;
  CollisionChecker collisions_;
  LocalIntegrator integrator_;
  ChartWorkspace work_;
  Rng rng_;
  LinearisedSteering steering_;
  VecX effort_limit_;
  std::vector<VecX> candidate_u_;  // the extension's candidate actions
  VecX predicted_;                 // each candidate's predicted distance to the target
  std::vector<int> order_;         // the candidates, closest prediction first
  ManifoldState candidate_;        // its state
  Motion motion_;                  // the best motion of the current extension
  Motion fallback_;                // its best-predicted action's whole motion (always_extend)
  long extensions_ = 0;
  // Each tree's linearisations (the forward tree's first), node by node:
  // whether known (0 not yet, 1 regular, -1 singular) and the numbers.
  struct Linearisations {
    std::vector<signed char> known;
    std::vector<double> values;
  };
  std::array<Linearisations, 2> linearisations_;
};

}  // namespace kinoatlas::detail
