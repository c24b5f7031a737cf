#pragma once
// What a search reports about itself, kept out of the search's loop: wall
// and CPU time, heap growth, the time spent in nearest-neighbour queries,
// growth marks at 1000, 2000, 5000, ... nodes, and the progress callback
// (which may ask the search to stop).

#include <kinoatlas/planning/motion_tree.hpp>
#include <kinoatlas/planning/plan_result.hpp>

#include <chrono>
#include <functional>

namespace kinoatlas::detail {

// The node counts where the cost of growth is recorded: 1000, 2000, 5000,
// 10000, 20000, ... A growth point stands for the last mark at or below its
// node count (two trees pass a mark by up to a node).
inline constexpr int kFirstGrowthMark = 1000;
int growth_mark_of(int nodes);

// CPU seconds the calling thread has used.
double thread_cpu_seconds();

// What the growth of the trees counts as it goes: one per thread (each
// lane of the paired search keeps its own, added in at the end, and the
// closest approach the least of theirs).
struct SearchCounts {
  using Clock = std::chrono::steady_clock;
  int timed_nearest(const MotionTree& tree, Eigen::Ref<const VecX> x) {
    const auto t0 = Clock::now();
    const int node = tree.nearest(x);
    nearest_time_s += std::chrono::duration<double>(Clock::now() - t0).count();
    return node;
  }
  SearchCounts& operator+=(const SearchCounts& other);

  double best_gap = 0.0;      // closest approach so far, metric
  long repeated_motions = 0;  // extensions that would have repeated a sibling
  long goal_tree_extensions = 0;
  double nearest_time_s = 0.0;
  double helper_cpu_s = 0.0;  // CPU time of threads other than the monitor's
};

class SearchMonitor {
 public:
  using Clock = std::chrono::steady_clock;
  // `count` fills the search's sizes (nodes per tree, charts) into stats.
  SearchMonitor(const PlanControl& control, std::uint64_t seed, std::function<void(PlannerStats&)> count);

  int nodes() {
    count_(stats_);
    return stats_.nodes;
  }
  // Counts the iteration; records a growth mark and reports progress when due.
  void end_iteration();
  long iterations() const { return stats_.iterations; }
  // The progress callback asked to stop.
  bool cancelled() const { return cancelled_; }
  // The statistics at the end of the search.
  PlannerStats finish();

  SearchCounts counts;

 private:
  void update();
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - wall_start_).count(); }

  const PlanControl& control_;
  std::function<void(PlannerStats&)> count_;
  PlannerStats stats_;
  Clock::time_point wall_start_;
  double cpu_start_, heap_start_;
  int growth_mark_ = kFirstGrowthMark;
  double next_report_;
  bool cancelled_ = false;
};

}  // namespace kinoatlas::detail
