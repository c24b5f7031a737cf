#pragma once
/// @file
/// States given by a user (a problem file, the command line): checked and
/// moved onto the constraint manifold, or refused with an InputError.

#include <kinoatlas/model/model.hpp>

#include <string>

namespace kinoatlas {

/// How far a user-given state may be from the manifold and still be moved
/// onto it silently (the reference states have residuals of about 4e-9).
inline constexpr double kStateTolerance = 1e-6;

/// Where a user-given state came from, for error messages.
struct StateOrigin {
  std::string file;  ///< file or "command line"
  int line = 0;
  std::string q_field, v_field;
};

/// InputError naming origin.v_field when a rate exceeds its joint's limit.
void require_within_velocity_limits(const Model& model, const VecX& v, const StateOrigin& origin);

/// Checks a user-given state (sizes, finite values, velocity limits, loop
/// closure, velocity constraint) and projects it onto the manifold. Beyond kStateTolerance it
/// throws InputError naming the origin, unless `force_projection` is set.
void accept_state(const Model& model, VecX& q, VecX& v, const StateOrigin& origin, bool force_projection = false);

}  // namespace kinoatlas
