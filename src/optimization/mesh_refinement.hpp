#pragma once
// Where the transcription's motion is not yet the true one: the mesh split
// where `check`'s re-simulation of an interval disagrees with its samples.

#include <kinoatlas/planning/check.hpp>

#include <vector>

namespace kinoatlas::detail {

struct MeshRefinement {
  std::vector<double> mesh;  // the new fractions (the old ones where nothing was split)
  int split = 0;             // intervals split
};

// Splits every interval whose re-simulation (report.interval_errors, of a
// motion with samples at the mesh's nodes) ends farther from its last
// sample than a quarter of the check's tolerances, into as many pieces as
// Hermite-Simpson's h^4 error needs to come within a tenth of them (2 to 8).
MeshRefinement refine_mesh(const CheckReport& report, const std::vector<double>& mesh);

}  // namespace kinoatlas::detail
