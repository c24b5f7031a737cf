#pragma once
/// @file
/// A local chart of the state-space manifold (paper, Section 3).
///
/// Distances are measured in scaled state coordinates s = S x (S =
/// StateManifold::scale(), the planner metric's units), so that a chart's
/// radius means the same along angles, rates and b. A chart at x_c on X has a
/// tangent basis T, orthonormal in scaled coordinates (the null space of
/// F_x S^-1 at x_c); chart coordinates are y = phi(x) = T^T S (x - x_c), and
/// psi(y) is the point of X whose tangential component is y, found by Newton
/// on [F(x); T^T S (x - x_c) - y] = 0. Its validity region is a ball of
/// radius rho in y, cut by the half-planes it shares with its neighbours, and
/// limited to where the manifold stays within chart_error of the tangent space.

#include <kinoatlas/manifold/manifold.hpp>

#include <Eigen/LU>

#include <algorithm>
#include <vector>

namespace kinoatlas {

struct NewtonSettings {
  double tolerance = 1e-12;  ///< on the residual's norm
  int max_iterations = 30;
};

/// Scratch for psi and chart construction.
struct ChartWorkspace {
  explicit ChartWorkspace(const StateManifold& manifold);
  ManifoldData manifold;
  MatX system;
  VecX rhs, step, y;
  Eigen::PartialPivLU<MatX> lu;
  long lu_serial = -1;      ///< the chart `lu` was factorised for (see Chart::psi)
  int last_iterations = 0;  ///< Newton iterations of the last psi
  /// Since construction, for profiles: psi calls, their Newton iterations
  /// and Jacobian factorisations.
  long psi_calls = 0, newton_iterations = 0, factorisations = 0;
};

/// Basis of the tangent space at x, orthonormal in scaled coordinates (the
/// null space of F_x(x) S^-1), into `basis` (n_x x dim). Throws
/// NumericalError when F_x has lost rank.
void tangent_basis(const StateManifold& manifold, const VecX& x, ChartWorkspace& work, MatX& basis);

/// Largest principal angle between two tangent spaces (radians).
double tangent_angle(const MatX& a, const MatX& b);
/// Whether tangent_angle(a, b) <= angle, without its SVD: the cosines of the
/// principal angles are the singular values of a^T b, so all are at least
/// cos(angle) exactly when (a^T b)^T (a^T b) - cos^2 I is positive definite
/// (a Cholesky factorisation succeeds).
bool tangent_angle_within(const MatX& a, const MatX& b, double angle);

class Chart {
 public:
  /// `basis` must be tangent_basis at `center`, which must lie on X.
  Chart(const StateManifold& manifold, VecX center, MatX basis, double radius);

  const VecX& center() const { return center_; }
  const MatX& basis() const { return basis_; }            // T, scaled coordinates
  const MatX& to_ambient() const { return to_ambient_; }  // S^-1 T: dx = S^-1 T dy
  const MatX& to_chart() const { return to_chart_; }      // T^T S: dy = T^T S dx
  int dim() const { return static_cast<int>(basis_.cols()); }

  /// y = T^T S (x - x_c), into y.
  void phi(const VecX& x, VecX& y) const;
  /// x = psi(y). Returns false (x unspecified) when Newton does not converge.
  /// Newton starts from the tangent point x_c + T y, or, given a nearby point
  /// `near` of X, from near + T (y - phi(near)): far from the centre of a
  /// curved chart that start is much closer. With `near`, Newton may also
  /// start with the factorised Jacobian of the previous psi in this chart
  /// (chord steps, refreshed as soon as they converge slowly): consecutive
  /// integration steps are close together.
  bool psi(const StateManifold& manifold, const VecX& y, VecX& x, ChartWorkspace& work,
           const NewtonSettings& newton = {}, const VecX* near = nullptr) const;
  /// The tangent-space point x_c + S^-1 T y.
  VecX tangent_point(const VecX& y) const { return center_ + to_ambient_ * y; }

  /// Validity radius: the atlas's chart_radius until the manifold is found to
  /// leave the tangent space (chart_error) closer to the centre.
  double radius() const { return radius_; }
  void shrink_radius(double radius) { radius_ = std::min(radius_, radius); }

  /// The polytope: half-planes { y : normal_i . y <= offset_i } in this
  /// chart's coordinates, the i-th induced by chart neighbours()[i].
  bool inside_polytope(const VecX& y) const;
  /// The half-plane y lies furthest beyond (-1 when y is inside them all).
  int most_violated_half_plane(const VecX& y) const;
  int half_plane_count() const { return static_cast<int>(neighbours_.size()); }
  Eigen::Map<const VecX, Eigen::Aligned16> half_plane_normal(int i) const {
    return {normals_.data() + stride_ * i, dim()};
  }
  double half_plane_offset(int i) const { return offsets_[i]; }
  const std::vector<int>& neighbours() const { return neighbours_; }
  void add_half_plane(const VecX& normal, double offset, int neighbour);
  /// Drops the half-planes (and their neighbours) that others make redundant
  /// within the box |y_j| <= box: the polytope inside that box is the same.
  void drop_redundant_half_planes(double box);
  /// Half-planes left by the last drop_redundant_half_planes (0 before one).
  int half_planes_kept() const { return kept_; }

 private:
  VecX center_;
  MatX basis_, to_ambient_, to_chart_;
  double radius_;
  long serial_;  ///< unique per chart object, to recognise a reusable factorisation
  /// Charts hold hundreds of half-planes where the atlas is dense: their
  /// normals in one block, rows of dim() doubles rounded up to an even count
  /// (each row 16-byte aligned: the same dot products as a VecX's).
  Eigen::Index stride_;
  std::vector<double, Eigen::aligned_allocator<double>> normals_;
  std::vector<double> offsets_;
  std::vector<int> neighbours_;
  int kept_ = 0;
};

}  // namespace kinoatlas
