#pragma once
/// @file
/// Everything of kinoatlas's public API, in pipeline order (docs/DESIGN.md):
/// load a model, build a problem, plan it, check the plan, execute it, draw it.

#include <kinoatlas/core/box_quadratic.hpp>
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/core/output_file.hpp>
#include <kinoatlas/core/nearest_index.hpp>
#include <kinoatlas/core/point_index.hpp>
#include <kinoatlas/core/termination.hpp>
#include <kinoatlas/core/types.hpp>
#include <kinoatlas/core/version.hpp>

#include <kinoatlas/model/closure.hpp>
#include <kinoatlas/model/closure_rows.hpp>
#include <kinoatlas/model/shape.hpp>
#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/collision/work_cell.hpp>
#include <kinoatlas/model/constraint_projection.hpp>
#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/model/kinematics.hpp>
#include <kinoatlas/model/spatial_kinematics.hpp>
#include <kinoatlas/model/task_space_state.hpp>
#include <kinoatlas/model/model.hpp>
#include <kinoatlas/model/model_io.hpp>
#include <kinoatlas/model/reachable_region.hpp>
#include <kinoatlas/model/state_input.hpp>

#include <kinoatlas/manifold/atlas.hpp>
#include <kinoatlas/manifold/chart.hpp>
#include <kinoatlas/manifold/integrator.hpp>
#include <kinoatlas/manifold/manifold.hpp>
#include <kinoatlas/manifold/metric.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>

#include <kinoatlas/trajectory/simulate.hpp>
#include <kinoatlas/trajectory/trajectory.hpp>

#include <kinoatlas/benchmark/benchmark.hpp>
#include <kinoatlas/benchmark/benchmark_grid.hpp>
#include <kinoatlas/benchmark/benchmark_summary.hpp>
#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/planning/gap_closing.hpp>
#include <kinoatlas/planning/motion_tree.hpp>
#include <kinoatlas/planning/plan_result.hpp>
#include <kinoatlas/planning/planner.hpp>
#include <kinoatlas/planning/problem.hpp>
#include <kinoatlas/planning/problem_io.hpp>
#include <kinoatlas/planning/steering.hpp>

#include <kinoatlas/optimization/optimize.hpp>
#include <kinoatlas/optimization/plan_and_optimize.hpp>

#include <kinoatlas/execution/computed_torque.hpp>
#include <kinoatlas/execution/simulated_robot.hpp>
#include <kinoatlas/execution/state_estimator.hpp>
#include <kinoatlas/execution/tracking.hpp>

#include <kinoatlas/benchmark/benchmark_database.hpp>
#include <kinoatlas/benchmark/benchmark_file.hpp>
#include <kinoatlas/benchmark/ompl_benchmark_log.hpp>
#include <kinoatlas/io/trajectory_file.hpp>

#include <kinoatlas/view/figures.hpp>
#include <kinoatlas/view/sketch.hpp>
