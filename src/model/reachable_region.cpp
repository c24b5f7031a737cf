#include <kinoatlas/core/error.hpp>
#include <kinoatlas/model/constraint_projection.hpp>
#include <kinoatlas/model/reachable_region.hpp>

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <utility>

namespace kinoatlas {

ReachableRegionSettings region_settings_for(int configuration_samples) {
  ReachableRegionSettings settings;
  settings.configuration_samples = configuration_samples;
  settings.singularity_samples = std::max(configuration_samples / 6, 1000);
  return settings;
}

namespace {

const EndEffector& require_end_effector(const Model& model) {
  if (!model.end_effector)
    throw InputError(model.source, 0, "end_effector",
                     "the model names no end effector, so there is no workspace to draw");
  return *model.end_effector;
}

// Joint values drawn uniformly: position limits where given, else a full
// turn for angles and +-1 m for slides.
void random_joints(const Model& model, std::mt19937_64& rng, VecX& q) {
  for (int i = 0; i < model.nq(); ++i) {
    const Joint& joint = model.joints[i];
    const double span = joint.type == JointType::revolute ? std::numbers::pi : 1.0;
    const double lo = joint.lower.value_or(-span), hi = joint.upper.value_or(span);
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
}

bool within_limits(const Model& model, const VecX& q) {
  for (int i = 0; i < model.nq(); ++i) {
    const Joint& joint = model.joints[i];
    if ((joint.lower && q[i] < *joint.lower) || (joint.upper && q[i] > *joint.upper)) return false;
  }
  return true;
}

}  // namespace

int working_mode(const Model& model, const VecX& q) {
  int mode = 0;
  for (std::size_t i = 0; i < model.working_mode.size(); ++i) {
    const int k = model.working_mode[i];
    if (wrapped(model.joints[k], q[k]) >= 0.0) mode |= 1 << i;
  }
  return mode;
}

int working_mode_count(const Model& model) { return 1 << model.working_mode.size(); }

std::string working_mode_label(const Model& model, int mode) {
  if (model.working_mode.empty()) return "all";
  std::string label;
  for (std::size_t i = 0; i < model.working_mode.size(); ++i) {
    if (i > 0) label += ' ';
    label += model.joints[model.working_mode[i]].name + ((mode >> i) & 1 ? "+" : "-");
  }
  return label;
}

bool project_to_singularity(const Model& model, VecX& q, DynamicsData& data) {
  if (model.ne() == 0) return false;
  const int ne = model.ne();
  MatX jacobian(ne + 1, model.nq());
  VecX residual(ne + 1);
  for (int it = 0; it < 30; ++it) {
    const double det = singularity_gradient(model, q, data);
    residual << data.closure.phi, det;
    if (!residual.allFinite()) return false;
    if (residual.norm() < 1e-12) return true;
    jacobian.topRows(ne) = data.closure.phi_q;
    if (data.det_gradient.allFinite()) {
      jacobian.row(ne) = data.det_gradient.transpose();
    } else {
      // Jacobi's formula divides by det; this close to det = 0 use central
      // differences instead.
      const double h = 1e-7;
      for (int k = 0; k < model.nq(); ++k) {
        VecX qh = q;
        qh[k] += h;
        const double up = singularity_function(model, qh, data);
        qh[k] -= 2 * h;
        jacobian(ne, k) = (up - singularity_function(model, qh, data)) / (2 * h);
      }
    }
    const Eigen::LDLT<MatX> gram(jacobian * jacobian.transpose());
    if (gram.info() != Eigen::Success || gram.vectorD().cwiseAbs().minCoeff() < 1e-14) return false;
    q -= jacobian.transpose() * gram.solve(residual);
  }
  return false;
}

Vec2 end_effector_position(const Model& model, const VecX& q, PathKinematics& scratch) {
  const EndEffector& ee = require_end_effector(model);
  return link_point_position(model, ee.link, ee.point, q, scratch);
}

Vec2 end_effector_velocity(const Model& model, const VecX& q, const VecX& v, PathKinematics& scratch) {
  const EndEffector& ee = require_end_effector(model);
  walk_path(model, model.link_paths[ee.link], ee.point, q, &v, scratch);
  return scratch.point_rate;
}

namespace {

// Configurations on C drawn at random, and where they put the end effector.
std::vector<Vec2> reached_points(const Model& model, int samples, std::mt19937_64& rng, ClosureData& closure,
                                 PathKinematics& walk) {
  VecX q(model.nq());
  std::vector<Vec2> reached;
  reached.reserve(samples);
  for (int s = 0; s < samples; ++s) {
    random_joints(model, rng, q);
    try {
      project_position(model, q, closure);
    } catch (const NumericalError&) {
      continue;  // a rank-deficient start: draw again
    }
    if (within_limits(model, q)) reached.push_back(end_effector_position(model, q, walk));
  }
  if (reached.empty())
    throw InputError(model.source, 0, "loops",
                     fmt::format("none of {} random configurations closes the loops within the joint limits", samples));
  return reached;
}

// The grid of cells over the points, marked where a point fell.
void mark_cells(const std::vector<Vec2>& reached, int grid_cells, ReachableRegion& ws) {
  Vec2 lo = reached.front(), hi = reached.front();
  for (const Vec2& p : reached) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = std::max((hi - lo).maxCoeff(), 1e-3);
  ws.cell = extent / grid_cells;
  ws.origin = lo - Vec2::Constant(ws.cell);
  ws.columns = static_cast<int>(std::ceil((hi.x() - ws.origin.x()) / ws.cell)) + 1;
  ws.rows = static_cast<int>(std::ceil((hi.y() - ws.origin.y()) / ws.cell)) + 1;
  ws.reached.assign(static_cast<std::size_t>(ws.rows) * ws.columns, 0);
  for (const Vec2& p : reached) {
    const Eigen::Vector2i c = ((p - ws.origin) / ws.cell).array().floor().cast<int>();
    ws.reached[static_cast<std::size_t>(c.y()) * ws.columns + c.x()] = 1;
  }
  // A cell missed by the sampling but whose four neighbours were reached is
  // a sampling hole, not a hole of the workspace.
  std::vector<std::uint8_t> filled = ws.reached;
  for (int row = 1; row + 1 < ws.rows; ++row)
    for (int col = 1; col + 1 < ws.columns; ++col)
      if (ws.reached_at(col - 1, row) && ws.reached_at(col + 1, row) && ws.reached_at(col, row - 1) &&
          ws.reached_at(col, row + 1))
        filled[static_cast<std::size_t>(row) * ws.columns + col] = 1;
  ws.reached = std::move(filled);
}

// The singularity set, one locus per working mode, thinned on a grid of
// half the cells' size.
void add_singularity_loci(const Model& model, int samples, std::mt19937_64& rng, DynamicsData& data,
                          PathKinematics& walk, ReachableRegion& ws) {
  const int modes = working_mode_count(model);
  for (int m = 0; m < modes; ++m) ws.loci.push_back({m, working_mode_label(model, m), {}, {}});
  if (model.ne() == 0) return;
  const double fine = 0.5 * ws.cell;
  std::set<std::pair<long, long>> taken[256];
  VecX q(model.nq());
  for (int s = 0; s < samples; ++s) {
    random_joints(model, rng, q);
    try {
      project_position(model, q, data.closure);
    } catch (const NumericalError&) {
      continue;
    }
    if (!project_to_singularity(model, q, data) || !within_limits(model, q)) continue;
    const Vec2 p = end_effector_position(model, q, walk);
    const int m = working_mode(model, q);
    const std::pair<long, long> key{std::lround(std::floor(p.x() / fine)), std::lround(std::floor(p.y() / fine))};
    if (!taken[m].insert(key).second) continue;
    ws.loci[m].points.push_back(p);
    ws.loci[m].configurations.push_back(q);
  }
}

}  // namespace

ReachableRegion compute_reachable_region(const Model& model, const ReachableRegionSettings& settings) {
  require_planar(model, "the workspace");
  require_end_effector(model);
  std::mt19937_64 rng(settings.seed);  // one stream: the configurations, then the singular ones
  DynamicsData data(model);
  PathKinematics walk(model);
  ReachableRegion ws;
  mark_cells(reached_points(model, settings.configuration_samples, rng, data.closure, walk), settings.grid_cells, ws);
  add_singularity_loci(model, settings.singularity_samples, rng, data, walk, ws);
  return ws;
}

}  // namespace kinoatlas
