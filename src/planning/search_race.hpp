#pragma once
// The searches of one plan on several threads (planner.threads) race to a
// meeting of their trees. The winner is the search that meets in the fewest
// iterations (ties: the lowest index), which depends on the seeds only,
// never on how the threads were scheduled; a search stops as soon as it can
// no longer win.

#include <kinoatlas/planning/problem.hpp>

#include <atomic>
#include <cstdint>
#include <limits>

namespace kinoatlas::detail {

class SearchRace {
 public:
  // Search `index` has run `iterations` iterations without meeting: true
  // when another search has already met in fewer (or as many, with a lower
  // index) than this one still could.
  bool lost(long iterations, int index) const { return key(iterations + 1, index) > best_.load(); }

  // Search `index` met after `iterations` iterations.
  void finished(long iterations, int index) {
    const std::uint64_t mine = key(iterations, index);
    std::uint64_t best = best_.load();
    while (mine < best && !best_.compare_exchange_weak(best, mine)) {
    }
  }

  // The index of the winner, or -1 when no search met.
  int winner() const {
    const std::uint64_t best = best_.load();
    return best == kNone ? -1 : static_cast<int>(best % kMaxSearches);
  }

 private:
  static constexpr std::uint64_t kMaxSearches = kMaxPlannerThreads;
  static constexpr std::uint64_t kNone = std::numeric_limits<std::uint64_t>::max();
  // (iterations, index) in lexicographic order as one number.
  static std::uint64_t key(long iterations, int index) {
    return static_cast<std::uint64_t>(iterations) * kMaxSearches + static_cast<std::uint64_t>(index);
  }
  std::atomic<std::uint64_t> best_{kNone};
};

}  // namespace kinoatlas::detail
