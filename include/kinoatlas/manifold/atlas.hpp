#pragma once
/// @file
/// An atlas of the state-space manifold, built on the fly (paper, Section 3):
/// charts are added where the motion leaves the existing ones, neighbouring
/// charts split their overlap with a half-plane each (so charts do not
/// overlap without bound), and the atlas draws samples of X.

#include <kinoatlas/manifold/chart.hpp>
#include <kinoatlas/core/point_index.hpp>

#include <random>
#include <vector>

namespace kinoatlas {

/// The atlas's parameters, settable from a problem file (docs/MANIFOLD.md).
/// Lengths are in scaled state coordinates (StateManifold::scale()).
struct AtlasSettings {
  double chart_radius = 2.0;     ///< rho: validity radius in chart coordinates
  double sampling_radius = 4.0;  ///< R: samples are drawn in this ball of a random chart
  double chart_error = 0.1;      ///< epsilon: max distance from tangent space to manifold
  double chart_angle = 0.5;      ///< alpha (rad): max angle between neighbouring tangent spaces
  int max_charts = 1000000;
  NewtonSettings newton;  ///< for psi
};

class Atlas {
 public:
  Atlas(const StateManifold& manifold, AtlasSettings settings);
  Atlas(StateManifold&&, AtlasSettings) = delete;  ///< keeps a pointer: would dangle

  const StateManifold& manifold() const { return *manifold_; }
  const AtlasSettings& settings() const { return settings_; }
  int size() const { return static_cast<int>(charts_.size()); }
  const Chart& chart(int index) const { return charts_[index]; }

  /// Adds a chart centred at x (which must lie on X) and links it with the
  /// charts whose centres are near. Returns its index. Throws NumericalError
  /// when the atlas is full or F_x has lost rank at x.
  int add_chart(const VecX& x, ChartWorkspace& work);
  int add_chart(const VecX& x, MatX basis);

  /// Whether chart `index` is valid at x (on X): y = phi(x) within the
  /// chart's radius (rho, or less once shrunk) and polytope, and x within
  /// chart_error of the tangent space.
  bool covers(int index, const VecX& x, VecX& y) const;

  /// The chart to continue in once x has left chart `current`: an existing
  /// chart that covers x with a tangent space within chart_angle of x's (its
  /// neighbours first, then any chart centred within rho of x), else a new
  /// chart at x.
  int switch_chart(int current, const VecX& x, ChartWorkspace& work);
  /// A chart for x with no current one: any usable chart centred within rho
  /// of x, else a new chart at x.
  int chart_at(const VecX& x, ChartWorkspace& work);

  /// A planner target: a random chart, y uniform in its sampling ball (and
  /// its polytope), returned as the tangent-space point x_c + T y.
  VecX sample_target(Rng& rng) const;
  /// A random point of X: y uniform in a random chart's ball and polytope,
  /// mapped by psi. Returns false when Newton fails or the point is outside
  /// the chart's validity region (the manifold too far from the tangent
  /// space there); draw again.
  bool sample_state(Rng& rng, VecX& x, ChartWorkspace& work) const;

 private:
  int nearby_or_new_chart(int skip, const VecX& x, MatX basis);
  VecX uniform_in_ball(Rng& rng, double radius) const;
  bool usable(int index, const VecX& x, const MatX& basis, VecX& y) const;
  double tangent_error(const Chart& c, const VecX& x, const VecX& y) const;

  const StateManifold* manifold_;
  AtlasSettings settings_;
  std::vector<Chart> charts_;
  PointIndex centres_;  ///< scaled chart centres
  mutable std::vector<int> found_;
  VecX scaled_;
};

}  // namespace kinoatlas
