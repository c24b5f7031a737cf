#include "optimization/mesh_refinement.hpp"

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace kinoatlas::detail {

namespace {

// An interval is split when its error passes this share of the tolerances,
// into pieces whose error is about kSplitTarget of them: the next round's
// optimum moves, and the margin keeps most of its intervals within them.
constexpr double kSplitAbove = 0.25;
constexpr double kSplitTarget = 0.1;
constexpr int kNeighbours = 2;

// How far one interval's re-simulation ends from its last sample, relative
// to the tolerances.
double interval_error(const Model& model, const Sample& from, const Sample& to, const CheckTolerances& tol,
                      ProjectedRk4& rk4) {
  const double dt = to.t - from.t;
  const int steps = std::max(1, static_cast<int>(std::ceil(dt / tol.resimulation_step)));
  VecX q = from.q, v = from.v;
  try {
    for (int i = 0; i < steps; ++i) rk4.step(model, q, v, from.u, dt / steps);
  } catch (const NumericalError&) {
    return std::numeric_limits<double>::infinity();
  }
  return std::max((q - to.q).cwiseAbs().maxCoeff() / tol.resimulation_q,
                  (v - to.v).cwiseAbs().maxCoeff() / tol.resimulation_v);
}

}  // namespace

MeshRefinement refine_mesh(const Problem& problem, const Trajectory& motion, const std::vector<double>& mesh,
                           const CheckTolerances& tolerances) {
  const int n = static_cast<int>(mesh.size());
  std::vector<int> pieces(n, 1);
  ProjectedRk4 rk4(problem.model);
  for (int k = 0; k < n; ++k) {
    const double error = interval_error(problem.model, motion.samples[k], motion.samples[k + 1], tolerances, rk4);
    if (error > kSplitAbove)
      pieces[k] = static_cast<int>(std::clamp(std::ceil(std::pow(error / kSplitTarget, 0.25)), 2.0, 8.0));
  }
  // Each interval split as finely as its worst neighbour within kNeighbours:
  // the next round's optimum moves a fast stretch of motion into coarser
  // intervals next to it when it can.
  MeshRefinement out;
  for (int k = 0; k < n; ++k) {
    int p = 1;
    for (int j = std::max(0, k - kNeighbours); j <= std::min(n - 1, k + kNeighbours); ++j) p = std::max(p, pieces[j]);
    if (p > 1) ++out.split;
    out.mesh.insert(out.mesh.end(), p, mesh[k] / p);
  }
  return out;
}

}  // namespace kinoatlas::detail
