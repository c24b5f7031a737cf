#pragma once
/// @file
/// A growing set of points with radius queries under the Euclidean
/// distance: nanoflann's dynamic k-d tree over a flat array, for the atlas'
/// chart centres (which take the points found in nanoflann's order).
/// Insertion is amortised O(log n) rebuilds; queries are sub-linear. The
/// planner's trees ask for nearest points: NearestIndex.

#include <kinoatlas/core/types.hpp>

#include <memory>
#include <utility>
#include <vector>

namespace kinoatlas {

class PointIndex {
 public:
  explicit PointIndex(int dim);
  ~PointIndex();
  PointIndex(PointIndex&&) noexcept;
  PointIndex& operator=(PointIndex&&) noexcept;

  int dim() const { return dim_; }
  int size() const;

  /// Adds a point; its index is the number of points added before it.
  int add(const double* point);
  int add(const VecX& point) { return add(point.data()); }

  /// All points within `radius` of `query`, into `out` (cleared first).
  void within(const double* query, double radius, std::vector<int>& out) const;

  const double* point(int index) const;

 private:
  struct Tree;
  int dim_;
  std::unique_ptr<Tree> tree_;
  mutable std::vector<std::pair<int, double>> hits_;
};

}  // namespace kinoatlas
