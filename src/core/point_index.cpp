#include <kinoatlas/core/point_index.hpp>

#include <nanoflann.hpp>

namespace kinoatlas {

namespace {

// The dataset interface nanoflann reads points through.
struct FlatPoints {
  const std::vector<double>* coords;
  int dim;
  std::size_t kdtree_get_point_count() const { return coords->size() / dim; }
  double kdtree_get_pt(std::size_t index, std::size_t d) const { return (*coords)[index * dim + d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using DynamicTree =
    nanoflann::KDTreeSingleIndexDynamicAdaptor<nanoflann::L2_Simple_Adaptor<double, FlatPoints>, FlatPoints, -1, int>;

}  // namespace

// Lives on the heap, so the dataset pointer into it stays valid when a
// PointIndex is moved.
struct PointIndex::Tree {
  explicit Tree(int dim) : points{&coords, dim}, index(dim, points, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}
  std::vector<double> coords;
  FlatPoints points;
  DynamicTree index;
};

PointIndex::PointIndex(int dim) : dim_(dim), tree_(std::make_unique<Tree>(dim)) {}
PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

int PointIndex::size() const { return static_cast<int>(tree_->coords.size() / dim_); }

const double* PointIndex::point(int index) const { return tree_->coords.data() + index * dim_; }

int PointIndex::add(const double* point) {
  const int index = size();
  tree_->coords.insert(tree_->coords.end(), point, point + dim_);
  tree_->index.addPoints(index, index);
  return index;
}

void PointIndex::within(const double* query, double radius, std::vector<int>& out) const {
  out.clear();
  hits_.clear();
  nanoflann::RadiusResultSet<double, int> result(radius * radius, hits_);  // squared for L2
  tree_->index.findNeighbors(result, query, nanoflann::SearchParams());
  for (const auto& hit : hits_) out.push_back(hit.first);
}

}  // namespace kinoatlas
