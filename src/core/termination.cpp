#include <kinoatlas/core/termination.hpp>

namespace kinoatlas {

namespace {

Termination::Clock::time_point deadline_after(double seconds) {
  // Beyond a century the deadline is "never" (and the clock cannot overflow).
  if (!(seconds < 3e9)) return Termination::Clock::time_point::max();
  return Termination::Clock::now() +
         std::chrono::duration_cast<Termination::Clock::duration>(std::chrono::duration<double>(seconds));
}

}  // namespace

Termination::Termination(double seconds, std::stop_token stop)
    : deadline_(deadline_after(seconds)), stop_(std::move(stop)) {}

}  // namespace kinoatlas
