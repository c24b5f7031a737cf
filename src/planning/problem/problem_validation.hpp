#pragma once
// The one set of checks of a Problem (problem.hpp), with the lines where
// the loader found each field, so that its errors name them.

#include <kinoatlas/planning/problem.hpp>

#include <map>
#include <string>

namespace kinoatlas::detail {

// Field name ("planner.step") -> 1-based line in problem.source.
using FieldLines = std::map<std::string, int>;

void validate_problem(const Problem& problem, const FieldLines& lines);

}  // namespace kinoatlas::detail
