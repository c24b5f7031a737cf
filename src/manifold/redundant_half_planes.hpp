#pragma once
// Which half-planes of a chart's polytope still bound it where the atlas
// looks: a chart in a dense atlas is linked with hundreds of neighbours, and
// most of their bisectors lie behind others (docs/MANIFOLD.md, section 4).

#include <vector>

namespace kinoatlas {

// The half-planes { y : normals_i . y <= offsets_i } in R^dim, rows of
// `normals` `stride` doubles apart, every offset > 0 (the origin strictly
// inside). Returns, per half-plane, whether it is needed to bound the
// polytope within the box |y_j| <= box: dropping those marked false leaves
// the polytope within the box unchanged. Conservative: when the test cannot
// be made (Qhull fails, an offset not > 0, a dimension outside 2..8) every
// one is needed.
std::vector<bool> bounding_half_planes(const double* normals, long stride, const std::vector<double>& offsets, int dim,
                                       double box);

}  // namespace kinoatlas
