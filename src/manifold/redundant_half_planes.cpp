#include "manifold/redundant_half_planes.hpp"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace kinoatlas {

// Polar duality: with the origin inside, { y : p_i . y <= 1 } is the polar
// of conv({0} and the p_i), so a half-plane bounds the polytope exactly when
// its dual point p_i = n_i / o_i is a vertex of that hull. The box
// |y_j| <= r is the polar of the cross-polytope conv(+-e_j / r): adding its
// 2 dim vertices to the hull clips the polytope to the box (and keeps the
// hull full-dimensional, which Qhull needs).
std::vector<bool> bounding_half_planes(const double* normals, long stride, const std::vector<double>& offsets, int dim,
                                       double box) {
  const int n = static_cast<int>(offsets.size());
  std::vector<bool> needed(n, true);
  if (dim < 2 || dim > 8 || n == 0) return needed;  // Qhull's cost grows fast with the dimension
  // The duality needs the origin strictly inside every half-plane.
  if (!std::all_of(offsets.begin(), offsets.end(), [](double o) { return o > 0.0; })) return needed;
  std::vector<double> points(static_cast<std::size_t>(n + 2 * dim) * dim, 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < dim; ++j) points[i * dim + j] = normals[i * stride + j] / offsets[i];
  if (!std::all_of(points.begin(), points.end(), [](double p) { return std::isfinite(p); })) return needed;
  for (int j = 0; j < dim; ++j) {
    points[(n + 2 * j) * dim + j] = 1.0 / box;
    points[(n + 2 * j + 1) * dim + j] = -1.0 / box;
  }
  // Qhull reports errors through a return code and writes its messages to
  // a stream: keep them in memory, out of the user's stderr.
  char* messages = nullptr;
  std::size_t length = 0;
  FILE* errors = open_memstream(&messages, &length);
  if (!errors) return needed;
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, errors);
  char options[] = "qhull";
  if (qh_new_qhull(qh, dim, n + 2 * dim, points.data(), False, options, nullptr, errors) == 0) {
    std::fill(needed.begin(), needed.end(), false);
    vertexT* vertex;
    FORALLvertices {
      const int id = qh_pointid(qh, vertex->point);
      if (id >= 0 && id < n) needed[id] = true;
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int still_long, total_long;
  qh_memfreeshort(qh, &still_long, &total_long);
  std::fclose(errors);
  std::free(messages);
  return needed;
}

}  // namespace kinoatlas
