#include <kinoatlas/model/closure_rows.hpp>

#include <kinoatlas/model/closure.hpp>

#include <Eigen/QR>

#include <algorithm>

namespace kinoatlas {

ClosureRank select_closure_rows(Model& model, const VecX& q) {
  const int rows = model.rows_per_loop() * static_cast<int>(model.loops.size());
  if (!model.spatial) return {rows, rows};
  ClosureData data(model);
  VecX phi;
  MatX phi_q;
  compute_all_spatial_closure_rows(model, q, phi, phi_q, data);

  // Pivoted QR of Phi_q^T picks its columns (our rows) in order of how much
  // each adds to the span of those before it.
  Eigen::ColPivHouseholderQR<MatX> qr(phi_q.transpose());
  qr.setThreshold(kClosureRankTolerance);
  const int rank = static_cast<int>(qr.rank());
  model.closure_rows.clear();
  for (int i = 0; i < rank; ++i) model.closure_rows.push_back(qr.colsPermutation().indices()[i]);
  std::sort(model.closure_rows.begin(), model.closure_rows.end());
  return {rows, rank};
}

}  // namespace kinoatlas
