#pragma once
// Solving the transcription (transcription.hpp) with Ipopt: the one place
// that knows the solver.

#include "optimization/transcription.hpp"

#include <kinoatlas/core/termination.hpp>

#include <functional>
#include <string>

namespace kinoatlas::detail {

struct NlpOutcome {
  enum class End { converged, stopped, infeasible, failed } end = End::failed;
  std::string reason;  // Ipopt's status, in words
  VecX z;              // the last iterate (the solution when converged)
  int iterations = 0;
  double jacobian_time_s = 0.0;
};

// Minimises the transcription's objective from z0 within the bounds, until
// Ipopt converges, fails, or `termination` or `progress` (called about every
// progress_interval s with the iterations so far; false stops) ends it.
NlpOutcome solve_nlp(Transcription& nlp, const Bounds& variables, const VecX& z0, const OptimizeSettings& settings,
                     const Termination& termination, const std::function<bool(int)>& progress,
                     double progress_interval);

}  // namespace kinoatlas::detail
