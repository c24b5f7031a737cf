#pragma once
/// @file
/// Figures of a plan: the interactive page, snapshot strips, time plots and
/// the workspace with its singularity loci (docs/RENDER.md).
///
/// Everything is computed here, in C++, from the model; the page's script
/// only moves what is drawn.

#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/planning/plan_result.hpp>
#include <kinoatlas/view/sketch.hpp>
#include <kinoatlas/model/reachable_region.hpp>

#include <optional>
#include <string>
#include <vector>

namespace kinoatlas {

/// One quantity against time. `limits` are drawn as dashed lines; where
/// `band` > 0 the strip |value| < band is shaded (the singularity margin).
struct TimeSeries {
  std::string name;
  std::vector<double> values;  ///< one per sample
  std::vector<double> t;       ///< the series' own sample times (empty: the motion's)
  bool beside = false;         ///< another motion's (add_beside), drawn dashed
};
struct TimePlot {
  std::string kind;  ///< torques, singularity, velocities, energy
  std::string title, unit;
  std::vector<TimeSeries> series;
  std::vector<double> limits;
  double band = 0.0;
  bool steps = false;  ///< values hold from one sample to the next (actions)
};
/// The plot kinds, in page order; "clearance" only for problems that check
/// collision pairs.
inline const std::vector<std::string> kPlotKinds = {"torques", "singularity", "velocities", "energy", "clearance"};

/// A spatial model's motion in 3-D (the planar fields of MotionFigures stay
/// empty for it).
struct SpatialMotion {
  struct Frame {  // a link's frame in the world
    Vec3 position = Vec3::Zero();
    Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  };
  std::vector<std::vector<Vec3>> poses;         ///< the sketch's points per sample
  std::vector<std::vector<Frame>> link_frames;  ///< per sample, per link
  std::vector<Vec3> start_pose, goal_pose;
  Vec3 goal_velocity = Vec3::Zero();  ///< of the end effector
  /// The end effector link's orientation at the goal (identity without one).
  Eigen::Quaterniond goal_orientation = Eigen::Quaterniond::Identity();
};

/// What a motion looks like, sample by sample.
struct MotionFigures {
  MechanismSketch sketch;
  std::vector<double> t;
  std::vector<std::vector<Vec2>> poses;        ///< the sketch's points per sample
  std::vector<std::vector<Vec3>> link_frames;  ///< per sample, per link: (x, y, angle) of its frame
  std::vector<Obstacle> obstacles;             ///< the problem's, drawn in the scene
  std::vector<int> modes;                      ///< working mode per sample
  std::vector<TimePlot> plots;                 ///< in kPlotKinds order (those that apply)
  std::vector<Vec2> start_pose, goal_pose;
  Vec2 goal_velocity{0.0, 0.0};          ///< of the end effector (zero without one)
  std::optional<SpatialMotion> spatial;  ///< a spatial model's poses and frames
  std::vector<Vec2> beside_trace;        ///< another motion's end-effector path (add_beside), planar
};

/// Throws InputError when the trajectory does not belong to the problem's model.
MotionFigures describe_motion(const Problem& problem, const Trajectory& trajectory);

/// Draws `other` beside `motion` (both of one problem): each plot gains
/// other's series of its kind, dashed on their own times, and the planar
/// scene its end-effector path, dashed grey.
void add_beside(MotionFigures& motion, const MotionFigures& other);

/// What `kinoatlas render` draws, by the output's extension: ".html" the
/// page (with the check report and `stats` when given), ".svg" the strip of
/// `frames` snapshots (1-100). The workspace and loci come from `samples`
/// random configurations (1000-2000000); a spatial model's page is a 3-D
/// scene and its strip an oblique view, without workspace or loci.
/// InputError for another extension, a model without an end effector or
/// settings out of range.
struct RenderSettings {
  int frames = 8;
  int samples = 200000;
  /// Another motion of the problem drawn beside this one (the plan an
  /// optimized motion came from): add_beside.
  const Trajectory* beside = nullptr;
};
std::string render_figure(const Problem& problem, const Trajectory& trajectory, const PlannerStats* stats,
                          const std::string& extension, const RenderSettings& settings = {});

/// A self-contained page (no network access): animation, loci, plots, and
/// the plan's statistics when given.
std::string render_page_html(const Problem& problem, const Trajectory& trajectory, const PlannerStats* stats,
                             const MotionFigures& motion, const ReachableRegion& workspace, const CheckReport& check);
/// The page of a spatial model: a 3-D scene (three.js, inlined) to orbit and
/// zoom, the plots and the statistics.
std::string render_spatial_page_html(const Problem& problem, const Trajectory& trajectory, const PlannerStats* stats,
                                     const MotionFigures& motion, const CheckReport& check);
/// `frames` snapshots of a spatial motion seen by a fixed oblique camera.
std::string render_spatial_strip_svg(const Problem& problem, const MotionFigures& motion, int frames);
/// `frames` snapshots in a row, each with the current working mode's loci.
std::string render_strip_svg(const Problem& problem, const MotionFigures& motion, const ReachableRegion& workspace,
                             int frames);
/// One plot (kind from kPlotKinds); InputError naming `field` for another kind.
std::string render_plot_svg(const MotionFigures& motion, const std::string& kind, const std::string& field);
/// Two panels: every forward singularity, then the loci coloured by working mode.
/// With `obstacles`, they are drawn too (a work cell's obstacles over the workspace).
std::string render_workspace_svg(const Model& model, const ReachableRegion& workspace,
                                 const std::vector<Obstacle>& obstacles = {});

}  // namespace kinoatlas
