#include "search_monitor.hpp"

#include <algorithm>
#include <ctime>
#include <malloc.h>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define KINOATLAS_SANITIZED_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define KINOATLAS_SANITIZED_ALLOCATOR 1
#endif
#endif
#ifdef KINOATLAS_SANITIZED_ALLOCATOR
#include <sanitizer/allocator_interface.h>
#endif

namespace kinoatlas::detail {

namespace {

// The mark after `mark`: 1000, 2000, 5000, 10000, ...
int next_growth_mark(int mark) {
  int decade = 1;
  while (mark >= 10 * decade) decade *= 10;
  const int digit = mark / decade;
  return (digit == 1 ? 2 : digit == 2 ? 5 : 10) * decade;
}

}  // namespace

int growth_mark_of(int nodes) {
  int mark = kFirstGrowthMark;
  while (next_growth_mark(mark) <= nodes) mark = next_growth_mark(mark);
  return mark;
}

namespace {

// Bytes the heap has handed out and not taken back: glibc's count, or the
// sanitizer's where its allocator replaces glibc's (mallinfo2 then walks
// arenas nobody set up, and crashed on two threads at once).
double heap_in_use() {
#ifdef KINOATLAS_SANITIZED_ALLOCATOR
  return static_cast<double>(__sanitizer_get_current_allocated_bytes());
#else
  const struct mallinfo2 info = mallinfo2();
  return static_cast<double>(info.uordblks + info.hblkhd);
#endif
}

}  // namespace

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

SearchCounts& SearchCounts::operator+=(const SearchCounts& other) {
  repeated_motions += other.repeated_motions;
  goal_tree_extensions += other.goal_tree_extensions;
  nearest_time_s += other.nearest_time_s;
  helper_cpu_s += other.helper_cpu_s;
  return *this;
}

SearchMonitor::SearchMonitor(const PlanControl& control, std::uint64_t seed, std::function<void(PlannerStats&)> count)
    : control_(control),
      count_(std::move(count)),
      wall_start_(Clock::now()),
      cpu_start_(thread_cpu_seconds()),
      heap_start_(heap_in_use()),
      next_report_(control.progress_interval) {
  stats_.seed = stats_.search_seed = seed;
}

void SearchMonitor::update() {
  count_(stats_);
  stats_.planning_time_s = elapsed();
  stats_.cpu_time_s = thread_cpu_seconds() - cpu_start_ + counts.helper_cpu_s;
  stats_.nearest_time_s = counts.nearest_time_s;
  stats_.heap_bytes = heap_in_use() - heap_start_;
  stats_.best_gap = counts.best_gap;
  stats_.repeated_motions = counts.repeated_motions;
  stats_.goal_tree_extensions = counts.goal_tree_extensions;
}

void SearchMonitor::end_iteration() {
  ++stats_.iterations;
  if (nodes() >= growth_mark_) {
    update();
    stats_.growth.push_back(
        {stats_.nodes, stats_.iterations, stats_.planning_time_s, stats_.nearest_time_s, stats_.heap_bytes});
    growth_mark_ = next_growth_mark(growth_mark_);
  }
  if (control_.progress && elapsed() >= next_report_) {
    update();
    if (!control_.progress(stats_)) cancelled_ = true;
    next_report_ = elapsed() + control_.progress_interval;
  }
}

PlannerStats SearchMonitor::finish() {
  update();
  return stats_;
}

}  // namespace kinoatlas::detail
