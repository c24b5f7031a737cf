#include "optimization/mesh_refinement.hpp"

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace kinoatlas::detail {

namespace {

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
  MeshRefinement out;
  ProjectedRk4 rk4(problem.model);
  for (std::size_t k = 0; k < mesh.size(); ++k) {
    const double error = interval_error(problem.model, motion.samples[k], motion.samples[k + 1], tolerances, rk4);
    int pieces = 1;
    if (error > 0.5) pieces = static_cast<int>(std::clamp(std::ceil(std::pow(error / 0.25, 0.25)), 2.0, 8.0));
    if (pieces > 1) ++out.split;
    out.mesh.insert(out.mesh.end(), pieces, mesh[k] / pieces);
  }
  return out;
}

}  // namespace kinoatlas::detail
