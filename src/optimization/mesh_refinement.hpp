#pragma once
// Where the transcription's motion is not yet the true one: each interval
// re-simulated as `check` does, and the mesh split where it disagrees.

#include <kinoatlas/planning/check.hpp>

#include <vector>

namespace kinoatlas::detail {

struct MeshRefinement {
  std::vector<double> mesh;  // the new fractions (the old ones where nothing was split)
  int split = 0;             // intervals split
};

// Splits every interval of `motion` (samples at the mesh's nodes) whose
// re-simulation from its first sample ends farther from its last than a
// quarter of the check's tolerances, into as many pieces as
// Hermite-Simpson's h^4 error needs to come within a tenth of them (2 to 8).
MeshRefinement refine_mesh(const Problem& problem, const Trajectory& motion, const std::vector<double>& mesh,
                           const CheckTolerances& tolerances = {});

}  // namespace kinoatlas::detail
