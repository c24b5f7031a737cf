#pragma once
// A thread's own copy of a problem, and the manifold and metric made from
// it, built on the thread that reads it, so that it lies in that thread's
// part of the heap, away from what the other thread allocates: reading the
// caller's copy, which nothing writes, the paired search's goal tree grew up
// to 1.19x slower on its thread than on the calling one, and with its own
// copy as fast (the cause, presumably lines shared with the other thread's
// writes, was not pinned down).

#include <kinoatlas/manifold/manifold.hpp>
#include <kinoatlas/manifold/metric.hpp>
#include <kinoatlas/planning/problem.hpp>

namespace kinoatlas::detail {

struct ProblemCopy {
  explicit ProblemCopy(const Problem& original)
      : problem(original), manifold(problem.model, problem.avoidance), metric(manifold) {}
  ProblemCopy(const ProblemCopy&) = delete;  // the manifold refers to the problem's model
  ProblemCopy& operator=(const ProblemCopy&) = delete;

  const Problem problem;
  const StateManifold manifold;
  const StateMetric metric;
};

}  // namespace kinoatlas::detail
