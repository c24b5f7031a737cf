#pragma once
/// @file
/// A growing set of points with k-nearest queries under the Euclidean
/// distance, for the planner's trees: a few static nanoflann k-d trees over
/// consecutive runs of the points, each at least kMergeRatio times the size
/// of the next, searched largest first.
///
/// Why not nanoflann's dynamic index: it keeps one tree per bit of the
/// point count and searches the smallest first, so the large trees are
/// searched with the loose bound the small ones gave; here the largest tree
/// (most of the points) gives the bound the others are searched with, and
/// fewer, larger trees hold the points (docs/PLANNER.md, "The cost of a
/// node"). Radius queries, whose order the atlas depends on, stay with
/// PointIndex.

#include <kinoatlas/core/types.hpp>

#include <memory>
#include <vector>

namespace kinoatlas {

class NearestIndex {
 public:
  explicit NearestIndex(int dim);
  ~NearestIndex();
  NearestIndex(NearestIndex&&) noexcept;
  NearestIndex& operator=(NearestIndex&&) noexcept;

  int dim() const { return dim_; }
  int size() const { return static_cast<int>(coords_->size() / dim_); }

  /// Adds a point; its index is the number of points added before it.
  int add(const double* point);
  int add(const VecX& point) { return add(point.data()); }

  /// The k nearest points to `query`, nearest first, into `out` (cleared
  /// first; no allocation once `out` and the index have served a query of
  /// this k). With `approximation` eps > 0 each tree's search skips every
  /// cell whose squared distance times 1 + eps exceeds the k-th found's
  /// (nanoflann's eps, on squared distances): the nearest found is within
  /// sqrt(1 + eps) of the true nearest's distance. Exact searches give the
  /// same points as any exact k-d tree (ties aside).
  void nearest(const double* query, int k, std::vector<int>& out, double approximation = 0.0) const;

  const double* point(int index) const { return coords_->data() + static_cast<std::size_t>(index) * dim_; }

 private:
  struct Tree;
  struct Found;  ///< the k best so far, over the trees and the list
  void search_buffer(const double* query, Found& found) const;

  int dim_;
  std::unique_ptr<std::vector<double>> coords_;  ///< on the heap: the trees keep a pointer to it
  std::vector<std::unique_ptr<Tree>> trees_;     ///< over consecutive runs, oldest (largest) first
  int in_trees_ = 0;                             ///< points in trees_; the rest are searched one by one
  mutable std::vector<int> indices_;             ///< nearest's buffers
  mutable std::vector<double> distances_, cell_distances_;
};

}  // namespace kinoatlas
