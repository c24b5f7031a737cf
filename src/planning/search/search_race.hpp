#pragma once
// The searches of one plan on several threads (planner.threads) race to a
// meeting of their trees. The winner is the search that meets in the fewest
// iterations (ties: the lowest index), which depends on the seeds only,
// never on how the threads were scheduled; a search stops as soon as it can
// no longer win, also in the middle of closing a meeting's gap (which can
// take longer than the rest of the winner's search).

#include <kinoatlas/planning/problem.hpp>

#include <atomic>
#include <cstdint>
#include <limits>
#include <stop_token>
#include <vector>

namespace kinoatlas::detail {

class SearchRace {
 public:
  explicit SearchRace(int searches) : closing_(searches), losers_(searches) {}

  // Search `index` has run `iterations` iterations without meeting: true
  // when another search has already met in fewer (or as many, with a lower
  // index) than this one still could.
  bool lost(long iterations, int index) const { return key(iterations + 1, index) > best_.load(); }

  // Search `index` closes the gap of a meeting after `iterations`
  // iterations: the token is stopped once another search has met in fewer
  // (this meeting, and every later one, can no longer win).
  std::stop_token closing(long iterations, int index) {
    const std::uint64_t mine = key(iterations, index);
    closing_[index].store(mine);
    if (mine > best_.load()) losers_[index].request_stop();  // another finished before the store
    return losers_[index].get_token();
  }

  // Search `index` met after `iterations` iterations (its gap closed).
  void finished(long iterations, int index) {
    const std::uint64_t mine = key(iterations, index);
    std::uint64_t best = best_.load();
    while (mine < best && !best_.compare_exchange_weak(best, mine)) {
    }
    for (std::size_t k = 0; k < losers_.size(); ++k)
      if (closing_[k].load() > best_.load()) losers_[k].request_stop();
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
  std::vector<std::atomic<std::uint64_t>> closing_;  // per search; 0: no closing yet
  std::vector<std::stop_source> losers_;
};

}  // namespace kinoatlas::detail
