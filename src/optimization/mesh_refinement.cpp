#include "optimization/mesh_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace kinoatlas::detail {

namespace {

// An interval is split when its error passes this share of the tolerances,
// into pieces whose error is about kSplitTarget of them: the next round's
// optimum moves, and the margin keeps most of its intervals within them.
constexpr double kSplitAbove = 0.25;
constexpr double kSplitTarget = 0.1;
constexpr int kNeighbours = 2;

}  // namespace

MeshRefinement refine_mesh(const CheckReport& report, const std::vector<double>& mesh) {
  const int n = static_cast<int>(mesh.size());
  if (report.interval_errors.size() != mesh.size())
    throw std::invalid_argument("refine_mesh: the report is not of a motion on this mesh");
  std::vector<int> pieces(n, 1);
  for (int k = 0; k < n; ++k) {
    const double error = report.interval_errors[k];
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
