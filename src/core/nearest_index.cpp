#include <kinoatlas/core/nearest_index.hpp>

#include <nanoflann.hpp>

#include <algorithm>

namespace kinoatlas {

namespace {

// Points left out of the trees until there are this many: searched one by
// one, they cost less than trees of a few points.
constexpr int kBlock = 32;
// A run is merged into the tree before it once it holds at least 1 /
// kMergeRatio of that tree's points, so that a tree is at least kMergeRatio
// times the next and there are about log(n / kBlock) / log(kMergeRatio)
// trees. On the throw's states (a 4-dimensional set in 12 dimensions, 10^4
// to 2 x 10^6 points) a query took 0.44-0.61x the time of nanoflann's
// dynamic index with 8, 0.58-0.76x with 2; each point is built into trees
// about kMergeRatio times per level, 3x the insertion time, a few
// microseconds per point against about ten queries per node.
constexpr long kMergeRatio = 8;
constexpr int kLeafSize = 16;

// Points first..first + count - 1 of the index, as nanoflann reads them.
struct Run {
  const std::vector<double>* coords;
  int dim, first, count;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(count); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const {
    return (*coords)[(static_cast<std::size_t>(first) + i) * static_cast<std::size_t>(dim) + d];
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using StaticTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Run>, Run, -1, int>;

}  // namespace

// The k best so far over all trees, in the index's numbering: nanoflann's
// result set, each tree's point numbers shifted by its run's first.
struct NearestIndex::Found {
  nanoflann::KNNResultSet<double, int> best;
  int first = 0;
  std::size_t size() const { return best.size(); }
  bool full() const { return best.full(); }
  bool addPoint(double d, int i) { return best.addPoint(d, i + first); }
  double worstDist() const { return best.worstDist(); }
};

// Lives on the heap: nanoflann keeps a reference to its run.
struct NearestIndex::Tree {
  Tree(const std::vector<double>* coords, int dim, int first, int count)
      : run{coords, dim, first, count}, index(dim, run, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize)) {}
  Run run;
  StaticTree index;
};

NearestIndex::NearestIndex(int dim)
    : dim_(dim), coords_(std::make_unique<std::vector<double>>()), cell_distances_(static_cast<std::size_t>(dim)) {}
NearestIndex::~NearestIndex() = default;
NearestIndex::NearestIndex(NearestIndex&&) noexcept = default;
NearestIndex& NearestIndex::operator=(NearestIndex&&) noexcept = default;

int NearestIndex::add(const double* point) {
  const int index = size();
  coords_->insert(coords_->end(), point, point + dim_);
  if (size() - in_trees_ < kBlock) return index;
  // A tree of the last block, merged with the trees before it that are
  // less than kMergeRatio times its size.
  int first = in_trees_, count = kBlock;
  while (!trees_.empty() && count * kMergeRatio >= trees_.back()->run.count) {
    first = trees_.back()->run.first;
    count += trees_.back()->run.count;
    trees_.pop_back();
  }
  trees_.push_back(std::make_unique<Tree>(coords_.get(), dim_, first, count));
  in_trees_ = size();
  return index;
}

void NearestIndex::search_buffer(const double* query, Found& found) const {
  found.first = 0;
  for (int i = in_trees_; i < size(); ++i) {
    const double* p = point(i);
    double d = 0.0;
    for (int j = 0; j < dim_; ++j) d += (p[j] - query[j]) * (p[j] - query[j]);
    if (d < found.worstDist()) found.addPoint(d, i);  // the worst is +inf until k are found, as in a leaf
  }
}

void NearestIndex::nearest(const double* query, int k, std::vector<int>& out, double approximation) const {
  out.clear();
  k = std::min(k, size());
  if (k <= 0) return;
  indices_.resize(static_cast<std::size_t>(k));
  distances_.resize(static_cast<std::size_t>(k));
  Found found{nanoflann::KNNResultSet<double, int>(static_cast<std::size_t>(k))};
  found.best.init(indices_.data(), distances_.data());
  const float eps_error = 1.0f + static_cast<float>(approximation);
  // What nanoflann's findNeighbors does, with the cell distances kept
  // rather than allocated per search.
  for (const auto& tree : trees_) {
    found.first = tree->run.first;
    std::fill(cell_distances_.begin(), cell_distances_.end(), 0.0);
    const double distance = tree->index.computeInitialDistances(tree->index, query, cell_distances_);
    tree->index.searchLevel(found, query, tree->index.root_node, distance, cell_distances_, eps_error);
  }
  search_buffer(query, found);
  for (std::size_t i = 0; i < found.size(); ++i) out.push_back(indices_[i]);
}

}  // namespace kinoatlas
