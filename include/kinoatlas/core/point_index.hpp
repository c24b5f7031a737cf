#pragma once
/// @file
/// A growing set of points with nearest-neighbour and radius queries under
/// the Euclidean distance: nanoflann's dynamic k-d tree over a flat array.
/// Insertion is amortised O(log n) rebuilds; queries are sub-linear.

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

  /// The k nearest points to `query`, nearest first, into `out` (cleared
  /// first). With `approximation` eps > 0 the search skips every cell whose
  /// squared distance times 1 + eps exceeds the k-th found's (nanoflann's
  /// eps, on squared distances): the nearest found is within sqrt(1 + eps)
  /// of the true nearest's distance.
  void nearest(const double* query, int k, std::vector<int>& out, double approximation = 0.0) const;
  /// All points within `radius` of `query`, into `out` (cleared first).
  void within(const double* query, double radius, std::vector<int>& out) const;

  const double* point(int index) const;

 private:
  struct Tree;
  int dim_;
  std::unique_ptr<Tree> tree_;
  mutable std::vector<std::pair<int, double>> hits_;
  mutable std::vector<int> indices_;  ///< nearest's buffers: no allocation per query
  mutable std::vector<double> distances_;
};

}  // namespace kinoatlas
