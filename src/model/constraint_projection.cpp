#include <kinoatlas/core/error.hpp>
#include <kinoatlas/model/constraint_projection.hpp>

#include <Eigen/Cholesky>

#include <fmt/format.h>

#include <cmath>

namespace kinoatlas {

namespace {

// Solves (Phi_q Phi_q^T) y = r and returns Phi_q^T y: the minimum-norm
// correction whose image under Phi_q is r.
VecX minimum_norm_correction(const MatX& phi_q, const VecX& r) {
  const Eigen::LDLT<MatX> gram(phi_q * phi_q.transpose());
  if (gram.info() != Eigen::Success || gram.vectorD().cwiseAbs().minCoeff() < 1e-14)
    throw NumericalError("projection: the loop-closure Jacobian Phi_q has lost rank");
  return phi_q.transpose() * gram.solve(r);
}

}  // namespace

int project_position(const Model& model, VecX& q, ClosureData& data,
                     const ProjectionSettings& settings) {
  if (model.ne() == 0) return 0;
  for (int it = 0; it <= settings.max_iterations; ++it) {
    compute_closure(model, q, nullptr, ClosureOrder::jacobian, data);
    if (!data.phi.allFinite()) throw NumericalError("projection: closure residual is not finite");
    if (data.phi.norm() <= settings.tolerance) return it;
    q -= minimum_norm_correction(data.phi_q, data.phi);
  }
  throw NumericalError(fmt::format("projection: Newton did not close the loops in {} iterations "
                                   "(residual {:.3g})",
                                   settings.max_iterations, data.phi.norm()));
}

void project_velocity(const Model& model, const VecX& q, VecX& v, ClosureData& data) {
  if (model.ne() == 0) return;
  compute_closure(model, q, nullptr, ClosureOrder::jacobian, data);
  v -= minimum_norm_correction(data.phi_q, data.phi_q * v);
}

double position_residual(const Model& model, const VecX& q, ClosureData& data) {
  if (model.ne() == 0) return 0.0;
  compute_closure(model, q, nullptr, ClosureOrder::residual, data);
  return data.phi.norm();
}

double loop_position_residual(const Model& model, const VecX& q, ClosureData& data) {
  if (model.ne() == 0) return 0.0;
  compute_closure(model, q, nullptr, ClosureOrder::residual, data);
  // The position rows: x, y of each planar loop's (x, y, angle); in space
  // the kept rows among each loop's first three (position, then rotation).
  double sum = 0.0;
  for (int i = 0; i < model.ne(); ++i) {
    const bool position = model.spatial ? model.closure_rows[i] % 6 < 3 : i % 3 < 2;
    if (position) sum += data.phi[i] * data.phi[i];
  }
  return std::sqrt(sum);
}

double velocity_residual(const Model& model, const VecX& q, const VecX& v, ClosureData& data) {
  if (model.ne() == 0) return 0.0;
  compute_closure(model, q, nullptr, ClosureOrder::jacobian, data);
  return (data.phi_q * v).norm();
}

}  // namespace kinoatlas
