#pragma once
/// @file
/// The mechanism as a drawing: which points to draw, joined how.
///
/// Every link is drawn through the points where something is attached to it
/// (its joints, its loads, the end effector), in world coordinates for a
/// configuration q. The sketch is built once per model; sketch_positions
/// fills the points for one q.

#include <kinoatlas/model/kinematics.hpp>
#include <kinoatlas/model/spatial_kinematics.hpp>

#include <vector>

namespace kinoatlas {

struct MechanismSketch {
  struct Point {
    int link = 0;
    Vec3 local = Vec3::Zero();  ///< in the link frame (z = 0 in the plane)
  };
  std::vector<Point> points;
  std::vector<std::vector<int>> links;  ///< per link (0 = base): its points, in attachment order
  std::vector<int> joints;              ///< per joint: the point where it is drawn
  std::vector<int> loads;               ///< per body that is not a link's own mass
  int end_effector = -1;                ///< point index, -1 when the model names none
};

MechanismSketch sketch_mechanism(const Model& model);

/// World positions of the sketch's points at q, into `out` (resized once):
/// in the plane (x, y), in space (x, y, z).
void sketch_positions(const Model& model, const MechanismSketch& sketch, const VecX& q, std::vector<Vec2>& out,
                      PathKinematics& scratch);
void sketch_positions(const Model& model, const MechanismSketch& sketch, const VecX& q, std::vector<Vec3>& out,
                      SpatialPathKinematics& scratch);

}  // namespace kinoatlas
