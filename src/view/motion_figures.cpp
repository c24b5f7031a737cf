// describe_motion: the per-sample figures every drawing of a motion uses.
#include <kinoatlas/view/figures.hpp>
#include <kinoatlas/collision/collision_checker.hpp>

#include <algorithm>
#include <cmath>

namespace kinoatlas {

namespace {

// The distinct values of `values` (limits shared by several joints drawn once).
std::vector<double> distinct(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  return values;
}

std::vector<double> symmetric_limits(const std::vector<double>& bounds) {
  std::vector<double> limits;
  for (double b : distinct(bounds)) {
    limits.push_back(-b);
    limits.push_back(b);
  }
  return limits;
}

// The sketch's points and the link frames of every sample, in 3-D.
SpatialMotion spatial_motion(const Problem& problem, const Trajectory& trajectory, const MechanismSketch& sketch) {
  const Model& model = problem.model;
  SpatialPathKinematics walk(model);
  SpatialMotion m;
  m.poses.resize(trajectory.samples.size());
  m.link_frames.resize(trajectory.samples.size());
  for (std::size_t k = 0; k < trajectory.samples.size(); ++k) {
    const VecX& q = trajectory.samples[k].q;
    sketch_positions(model, sketch, q, m.poses[k], walk);
    for (std::size_t l = 0; l < model.links.size(); ++l) {
      walk_spatial_path(model, model.link_paths[l], Vec3::Zero(), q, nullptr, walk);
      m.link_frames[k].push_back({walk.point, Eigen::Quaterniond(walk.rotation)});
    }
  }
  sketch_positions(model, sketch, problem.start_q, m.start_pose, walk);
  sketch_positions(model, sketch, problem.goal_q, m.goal_pose, walk);
  if (model.end_effector) {
    walk_spatial_path(model, model.link_paths[model.end_effector->link], model.end_effector->point, problem.goal_q,
                      &problem.goal_v, walk);
    m.goal_velocity = walk.point_rate;
    m.goal_orientation = Eigen::Quaterniond(walk.rotation);
  }
  return m;
}

// The plots of a motion in the order they are drawn, their series empty.
struct MotionPlots {
  TimePlot torques, singularity, velocities, energy, clearance;
};

MotionPlots empty_plots(const Problem& problem, const CollisionChecker& collisions) {
  const Model& model = problem.model;
  TimePlot torques{"torques", "Actuator forces", "N m or N", {}, {}, 0.0, true};
  std::vector<double> effort_bounds;
  for (int a = 0; a < model.na(); ++a) {
    const Joint& joint = model.joints[model.actuated[a]];
    torques.series.push_back({"u " + joint.name, {}});
    effort_bounds.push_back(joint.effort_limit);
  }
  torques.limits = symmetric_limits(effort_bounds);

  TimePlot singularity{"singularity",
                       "Forward-singularity function det(Phi_r)",
                       "",
                       {{"det(Phi_r)", {}}},
                       {},
                       problem.avoidance.enabled ? problem.avoidance.margin : 0.0,
                       false};

  TimePlot velocities{"velocities", "Joint velocities", "rad/s or m/s", {}, {}, 0.0, false};
  std::vector<double> velocity_bounds;
  for (const Joint& joint : model.joints) {
    velocities.series.push_back({"v " + joint.name, {}});
    velocity_bounds.push_back(joint.velocity_limit);
  }
  velocities.limits = symmetric_limits(velocity_bounds);

  TimePlot energy{"energy", "Energy", "J", {{"total", {}}, {"kinetic", {}}, {"potential", {}}}, {}, 0.0, false};

  TimePlot clearance{
      "clearance", "Least distance of the checked pairs", "m", {{"distance", {}}}, {collisions.clearance()}, 0.0,
      false};
  return {torques, singularity, velocities, energy, clearance};
}

}  // namespace

MotionFigures describe_motion(const Problem& problem, const Trajectory& trajectory) {
  require_trajectory_of(problem.model, trajectory);
  const Model& model = problem.model;
  const std::size_t n = trajectory.samples.size();
  MotionFigures m;
  m.sketch = sketch_mechanism(model);
  PathKinematics walk(model);
  DynamicsData data(model);

  CollisionChecker collisions(model, problem.obstacles, problem.collisions);
  MotionPlots plots = empty_plots(problem, collisions);
  auto& [torques, singularity, velocities, energy, clearance] = plots;
  m.obstacles = problem.obstacles;

  m.t.reserve(n);
  m.modes.reserve(n);
  if (model.spatial) {
    m.spatial = spatial_motion(problem, trajectory, m.sketch);
  } else {
    m.link_frames.resize(n);
    m.poses.resize(n);
  }
  for (std::size_t k = 0; k < n; ++k) {
    const Sample& s = trajectory.samples[k];
    m.t.push_back(s.t);
    if (!model.spatial) {
      sketch_positions(model, m.sketch, s.q, m.poses[k], walk);
      for (std::size_t l = 0; l < model.links.size(); ++l) {
        if (l > 0) walk_path(model, model.link_paths[l], Vec3::Zero(), s.q, nullptr, walk);
        m.link_frames[k].push_back(l == 0 ? Vec3::Zero() : Vec3(walk.point.x(), walk.point.y(), walk.angle));
      }
    }
    if (collisions.active()) clearance.series[0].values.push_back(collisions.distance(s.q).distance);
    m.modes.push_back(working_mode(model, s.q));
    for (int a = 0; a < model.na(); ++a) torques.series[a].values.push_back(s.u[a]);
    singularity.series[0].values.push_back(singularity_function(model, s.q, data));
    for (int j = 0; j < model.nq(); ++j) velocities.series[j].values.push_back(s.v[j]);
    const double kinetic = kinetic_energy(model, s.q, s.v, data);
    const double potential = potential_energy(model, s.q, data);
    energy.series[0].values.push_back(kinetic + potential);
    energy.series[1].values.push_back(kinetic);
    energy.series[2].values.push_back(potential);
  }
  m.plots = {torques, singularity, velocities, energy};
  if (collisions.active()) m.plots.push_back(clearance);

  if (model.spatial) return m;
  sketch_positions(model, m.sketch, problem.start_q, m.start_pose, walk);
  sketch_positions(model, m.sketch, problem.goal_q, m.goal_pose, walk);
  if (model.end_effector) m.goal_velocity = end_effector_velocity(model, problem.goal_q, problem.goal_v, walk);
  return m;
}

void add_beside(MotionFigures& motion, const MotionFigures& other) {
  for (TimePlot& plot : motion.plots) {
    for (const TimePlot& theirs : other.plots) {
      if (theirs.kind != plot.kind) continue;
      for (TimeSeries series : theirs.series) {
        if (series.beside) continue;
        series.t = other.t;
        series.beside = true;
        plot.series.push_back(std::move(series));
      }
    }
  }
  const int ee = other.sketch.end_effector;
  motion.beside_trace.clear();
  if (ee >= 0)
    for (const auto& pose : other.poses) motion.beside_trace.push_back(pose[ee]);
}

}  // namespace kinoatlas
