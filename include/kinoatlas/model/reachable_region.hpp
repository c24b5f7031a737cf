#pragma once
/// @file
/// Where the end effector can go, and where it meets forward singularities.
///
/// Both come from sampling the configuration space C = {q : Phi(q) = 0}:
/// random joint values are projected onto C (minimum-norm Newton), and from
/// each such configuration a second Newton solve on {Phi = 0, det(Phi_r) = 0}
/// reaches the forward-singularity set. The end effector's positions give the
/// reachable region (on a grid) and the singularity loci, one locus per
/// working mode (model.working_mode), as in the paper's Fig. 3.

#include <kinoatlas/model/dynamics.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace kinoatlas {

/// The working mode of q: bit i set when coordinate working_mode[i], wrapped
/// to (-pi, pi], is >= 0. 0 for a model without working_mode.
int working_mode(const Model& model, const VecX& q);
int working_mode_count(const Model& model);  ///< 2^(number of mode coordinates)
/// "q2+ q4-", or "all" for a model without working_mode.
std::string working_mode_label(const Model& model, int mode);

/// Moves q (on or near C) onto {Phi = 0, det(Phi_r) = 0} by minimum-norm
/// Newton steps. Returns false when Newton does not converge (q is then
/// unspecified). A model without loops has no forward singularities: false.
bool project_to_singularity(const Model& model, VecX& q, DynamicsData& data);

/// World position of the end effector at q. Throws InputError (naming the
/// model file) when the model names no end effector.
Vec2 end_effector_position(const Model& model, const VecX& q, PathKinematics& scratch);
/// Its velocity J v.
Vec2 end_effector_velocity(const Model& model, const VecX& q, const VecX& v, PathKinematics& scratch);

struct ReachableRegionSettings {
  int configuration_samples = 200000;  ///< projected onto C, give the reachable region
  int singularity_samples = 30000;     ///< projected onto the singularity set
  int grid_cells = 200;                ///< cells along the region's longer side
  std::uint64_t seed = 1;
};

/// `configuration_samples` and the singularity samples scaled to them (one
/// sixth, at least 1000): what render and workspace draw.
ReachableRegionSettings region_settings_for(int configuration_samples);

struct SingularityLocus {
  int mode = 0;
  std::string label;
  std::vector<Vec2> points;          ///< end-effector positions, thinned to one per half cell
  std::vector<VecX> configurations;  ///< the singular configuration of each point
};

struct ReachableRegion {
  Vec2 origin{0.0, 0.0};  ///< lower-left corner of cell (0, 0)
  double cell = 0.0;      ///< m
  int columns = 0, rows = 0;
  std::vector<std::uint8_t> reached;   ///< rows x columns, row-major: 1 where the end effector went
  std::vector<SingularityLocus> loci;  ///< index = working mode

  bool reached_at(int column, int row) const {
    return column >= 0 && row >= 0 && column < columns && row < rows &&
           reached[static_cast<std::size_t>(row) * columns + column] != 0;
  }
  Vec2 cell_centre(int column, int row) const { return origin + cell * Vec2(column + 0.5, row + 0.5); }
};

/// Deterministic for a given seed. Throws InputError when the model names no
/// end effector.
ReachableRegion compute_reachable_region(const Model& model, const ReachableRegionSettings& settings = {});

}  // namespace kinoatlas
