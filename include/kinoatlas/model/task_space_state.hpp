#pragma once
/// @file
/// States given in task space: where the end effector is and how fast it
/// moves. The joint state that puts it there solves the loop closure and
/// the end effector's position together, F(q) = (Phi(q), x_ee(q) - x) = 0, by
/// Newton from a guess; the rates solve (Phi_q; J_ee) v = (0, xdot).

#include <kinoatlas/model/model.hpp>

#include <string>

namespace kinoatlas {

struct TaskSpaceSettings {
  double tolerance = 1e-12;  ///< on ||F(q)||
  int max_iterations = 50;
};

enum class TaskSpaceStatus {
  solved,
  no_end_effector,  ///< the model names none
  out_of_reach,     ///< Newton did not bring F to the tolerance
  underdetermined,  ///< the position leaves some coordinates free (3-RRR: its angle)
  outside_limits,   ///< solved, but a coordinate is beyond its position limits
};

struct TaskSpaceState {
  TaskSpaceStatus status = TaskSpaceStatus::solved;
  VecX q, v;
  double residual = 0.0;  ///< ||F(q)|| where Newton stopped
  int iterations = 0;
  int free_coordinates = 0;  ///< underdetermined: nq minus the rank of F_q
  int joint = -1;            ///< outside_limits: the first coordinate beyond them
  std::string message;       ///< what went wrong, for an error line
};

/// Solves for the joint state from a position and velocity of the model's
/// end effector (2 numbers each in a planar model, 3 in a spatial one),
/// starting Newton at `guess` (nq). For a spatial model all six closure rows
/// of every loop take part; a least-squares Newton step copes with dependent ones.
TaskSpaceState solve_task_space_state(const Model& model, const VecX& position, const VecX& velocity, const VecX& guess,
                                      const TaskSpaceSettings& settings = {});

}  // namespace kinoatlas
