#include <kinoatlas/manifold/chart.hpp>
#include <kinoatlas/core/error.hpp>
#include "manifold/redundant_half_planes.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

namespace kinoatlas {

ChartWorkspace::ChartWorkspace(const StateManifold& manifold)
    : manifold(manifold),
      system(MatX::Zero(manifold.ambient_dim(), manifold.ambient_dim())),
      rhs(VecX::Zero(manifold.ambient_dim())),
      step(VecX::Zero(manifold.ambient_dim())),
      y(VecX::Zero(manifold.dim())),
      lu(manifold.ambient_dim()) {}

void tangent_basis(const StateManifold& manifold, const VecX& x, ChartWorkspace& work, MatX& basis) {
  manifold.jacobian(x, work.manifold);
  const int nx = manifold.ambient_dim(), nf = manifold.equations();
  if (nf == 0) {  // an open chain without b: X is the whole state space (Eigen's QR of no rows crashes)
    basis = MatX::Identity(nx, nx);
    return;
  }
  // The last nx - nf columns of Q in (F_x S^-1)^T = Q R span the null space.
  const MatX scaled_jacobian = work.manifold.f_x * manifold.scale().cwiseInverse().asDiagonal();
  const Eigen::ColPivHouseholderQR<MatX> qr(scaled_jacobian.transpose());
  if (qr.rank() < nf) throw NumericalError(fmt::format("F_x has rank {} < {}: no tangent space here", qr.rank(), nf));
  const MatX q = qr.householderQ();
  basis = q.rightCols(nx - nf);
}

double tangent_angle(const MatX& a, const MatX& b) {
  const Eigen::JacobiSVD<MatX> svd(a.transpose() * b);
  const double smallest = svd.singularValues().minCoeff();  // cosine of the largest angle
  return std::acos(std::clamp(smallest, -1.0, 1.0));
}

bool tangent_angle_within(const MatX& a, const MatX& b, double angle) {
  const double c = std::cos(angle);
  if (!(c > 0.0)) return true;  // every angle is within pi/2
  const MatX cosines = a.transpose() * b;
  MatX gram = cosines.transpose() * cosines;
  gram.diagonal().array() -= c * c;
  return Eigen::LLT<MatX>(gram).info() == Eigen::Success;
}

namespace {
long next_serial() {
  static std::atomic<long> counter{0};
  return counter++;
}
}  // namespace

Chart::Chart(const StateManifold& manifold, VecX center, MatX basis, double radius)
    : center_(std::move(center)),
      basis_(std::move(basis)),
      to_ambient_(manifold.scale().cwiseInverse().asDiagonal() * basis_),
      to_chart_(basis_.transpose() * manifold.scale().asDiagonal()),
      radius_(radius),
      serial_(next_serial()),
      stride_(basis_.cols() + basis_.cols() % 2) {}

// Row by row, so that the difference x - x_c needs no temporary (a product
// would allocate one; this runs at every step, which allocates nothing).
void Chart::phi(const VecX& x, VecX& y) const {
  y.resize(dim());
  for (int i = 0; i < dim(); ++i) y[i] = to_chart_.row(i).dot(x - center_);
}

bool Chart::psi(const StateManifold& manifold, const VecX& y, VecX& x, ChartWorkspace& work,
                const NewtonSettings& newton, const VecX* near) const {
  const int nf = manifold.equations(), k = dim();
  if (near) {
    phi(*near, work.y);
    work.y = y - work.y;
    x = *near;
    x.noalias() += to_ambient_ * work.y;
  } else {
    x = center_;
    x.noalias() += to_ambient_ * y;
  }
  // Chord Newton: the factorised Jacobian [F_x; T^T S] is kept while the
  // residual keeps falling fast, and refreshed when it does not.
  double previous = std::numeric_limits<double>::infinity();
  bool fresh_jacobian = false;
  const bool reuse = near && work.lu_serial == serial_;
  ++work.psi_calls;
  for (int it = 0; it < newton.max_iterations; ++it) {
    manifold.residual(x, work.manifold);
    work.rhs.head(nf) = work.manifold.f;
    phi(x, work.y);
    work.rhs.tail(k) = work.y - y;
    if (!work.rhs.allFinite()) return false;
    // Converged, or stalled at the rounding level just above the tolerance.
    const double residual = work.rhs.norm();
    if (residual <= newton.tolerance || (residual <= 100 * newton.tolerance && residual > 0.5 * previous)) {
      work.last_iterations = it;
      work.newton_iterations += it;
      return true;
    }
    if ((it == 0 && !reuse) || (!fresh_jacobian && residual > 0.25 * previous)) {
      manifold.jacobian(x, work.manifold);
      work.system.topRows(nf) = work.manifold.f_x;
      work.system.bottomRows(k) = to_chart_;
      work.lu.compute(work.system);
      ++work.factorisations;
      work.lu_serial = serial_;
      fresh_jacobian = true;
    } else {
      fresh_jacobian = false;
    }
    previous = residual;
    work.step.noalias() = work.lu.solve(work.rhs);
    x -= work.step;
  }
  work.last_iterations = newton.max_iterations;
  work.newton_iterations += newton.max_iterations;
  return false;
}

bool Chart::inside_polytope(const VecX& y) const {
  for (int i = 0; i < half_plane_count(); ++i)
    if (half_plane_normal(i).dot(y) > offsets_[i]) return false;
  return true;
}

int Chart::most_violated_half_plane(const VecX& y) const {
  int worst = -1;
  double excess = 0.0;
  for (int i = 0; i < half_plane_count(); ++i) {
    const double e = half_plane_normal(i).dot(y) - offsets_[i];
    if (e > excess) {
      excess = e;
      worst = i;
    }
  }
  return worst;
}

void Chart::add_half_plane(const VecX& normal, double offset, int neighbour) {
  normals_.insert(normals_.end(), normal.data(), normal.data() + normal.size());
  normals_.resize(normals_.size() + static_cast<std::size_t>(stride_ - normal.size()), 0.0);
  offsets_.push_back(offset);
  neighbours_.push_back(neighbour);
}

void Chart::drop_redundant_half_planes(double box) {
  const std::vector<bool> needed = bounding_half_planes(normals_.data(), stride_, offsets_, dim(), box);
  int kept = 0;
  for (int i = 0; i < half_plane_count(); ++i) {
    if (!needed[i]) continue;
    std::copy_n(normals_.begin() + stride_ * i, stride_, normals_.begin() + stride_ * kept);
    offsets_[kept] = offsets_[i];
    neighbours_[kept] = neighbours_[i];
    ++kept;
  }
  // The block's capacity is what a chart holds (a new chart is linked with
  // all its neighbours at once): give back what the dropped ones took.
  normals_.resize(static_cast<std::size_t>(stride_ * kept));
  normals_.shrink_to_fit();
  offsets_.resize(kept);
  offsets_.shrink_to_fit();
  neighbours_.resize(kept);
  neighbours_.shrink_to_fit();
  kept_ = kept;
}

}  // namespace kinoatlas
