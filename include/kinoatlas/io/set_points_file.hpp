#pragma once
/// @file
/// Set-point files (docs/EXPORT.md): CSV with a header, or a
/// `trajectory_msgs/JointTrajectory` document (ROS's field names) in YAML
/// or JSON. Written atomically (core/output_file.hpp).

#include <kinoatlas/execution/set_points.hpp>

#include <string>

namespace kinoatlas {

enum class SetPointsFormat { csv, yaml, json };

/// The format a path's extension names: .csv, .yaml or .yml, .json.
/// InputError (field "out") for another one.
SetPointsFormat set_points_format_of(const std::string& path);
/// "csv", "yaml" or "json"; InputError (field "format") for another name.
SetPointsFormat parse_set_points_format(const std::string& name);
/// The format `name` names, or (when it is empty) the one of `path`'s extension.
SetPointsFormat set_points_format(const std::string& path, const std::string& name);

/// Columns t, then per joint J: J_position, J_velocity, J_acceleration,
/// J_effort (17 significant digits; names quoted as RFC 4180 asks).
std::string set_points_csv(const SetPoints& points);
/// header (seq, stamp, frame_id), joint_names, and points with positions,
/// velocities, accelerations, effort and time_from_start {secs, nsecs}.
std::string joint_trajectory_json(const SetPoints& points);
/// The same document in YAML (numbers in a form YAML 1.1 and 1.2 both read
/// as floats, names quoted).
std::string joint_trajectory_yaml(const SetPoints& points);

std::string set_points_text(const SetPoints& points, SetPointsFormat format);
void write_set_points(const SetPoints& points, const std::string& path, SetPointsFormat format);

}  // namespace kinoatlas
