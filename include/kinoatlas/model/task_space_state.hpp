#pragma once
/// @file
/// States given in task space: where the end effector is, how it is turned
/// and how fast it moves. The joint state that puts it there solves the loop
/// closure and the end effector's pose together, F(q) = (Phi(q), x_ee(q) - x,
/// e(q)) = 0, by Newton from a guess (e: the orientation error, when an
/// orientation is given); the rates solve (Phi_q; J_ee) v = (0, xdot, w).

#include <kinoatlas/model/model.hpp>

#include <optional>
#include <string>

namespace kinoatlas {

struct TaskSpaceSettings {
  double tolerance = 1e-12;  ///< on ||F(q)||
  int max_iterations = 50;
};

/// Where the end effector is to be and how it is to move.
struct EndEffectorTarget {
  VecX position;  ///< 2 numbers in a planar model, 3 in a spatial one
  VecX velocity;  ///< as many; empty: at rest
  /// The end effector link's orientation: its rotation in the world frame
  /// (spatial), or its angle in rad (planar: a rotation about z). Empty:
  /// only the position is given.
  std::optional<Mat3> orientation;
  VecX angular_velocity;  ///< world frame, rad/s: 3 numbers (spatial) or 1 (planar); empty: 0
};

/// R = Rz(yaw) Ry(pitch) Rx(roll), angles in rad.
Mat3 roll_pitch_yaw_rotation(double roll, double pitch, double yaw);

enum class TaskSpaceStatus {
  solved,
  no_end_effector,       ///< the model names none
  out_of_reach,          ///< Newton did not bring F to the tolerance
  underdetermined,       ///< the pose leaves some coordinates free (3-RRR's position: its angle)
  outside_limits,        ///< solved, but a coordinate is beyond its position limits
  velocity_unreachable,  ///< the joints cannot give the end effector this velocity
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

/// Solves for the joint state that puts the model's end effector at
/// `target`, starting Newton at `guess` (nq). For a spatial model all six
/// closure rows of every loop take part; a least-squares Newton step copes
/// with dependent ones.
TaskSpaceState solve_task_space_state(const Model& model, const EndEffectorTarget& target, const VecX& guess,
                                      const TaskSpaceSettings& settings = {});

/// The position and velocity alone.
TaskSpaceState solve_task_space_state(const Model& model, const VecX& position, const VecX& velocity, const VecX& guess,
                                      const TaskSpaceSettings& settings = {});

}  // namespace kinoatlas
