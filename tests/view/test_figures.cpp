// The figures of a motion (figures.hpp): what they contain, not how they look
// (the browser test, tests/browser_test.sh, looks at them).
#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/view/figures.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>

namespace kinoatlas {
namespace {

// The problem's robot from its start state under the constant action u.
Trajectory motion_from_start(const Problem& problem, const VecX& u, double duration) {
  SimulationRequest request;
  request.q0 = problem.start_q;
  request.v0 = problem.start_v;
  request.u = u;
  request.duration = duration;
  return simulate(problem.model, request).trajectory;
}

struct Fixture {
  Problem problem = testing::shipped_problem("five_bar_throw");
  Trajectory trajectory = motion_from_start(problem, Vec2(3.0, -2.0), 0.6);
  ReachableRegion workspace;
  Fixture() {
    ReachableRegionSettings settings;
    settings.configuration_samples = 20000;
    settings.singularity_samples = 3000;
    workspace = compute_reachable_region(problem.model, settings);
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(Sketch, FiveBarDrawsEveryJointLoadAndTheEndEffector) {
  const Model model = testing::shipped_model("five_bar");
  const MechanismSketch sketch = sketch_mechanism(model);
  EXPECT_EQ(sketch.joints.size(), 5u);
  EXPECT_EQ(sketch.loads.size(), 1u);     // the weight at Q
  ASSERT_EQ(sketch.links.size(), 5u);     // base and four links
  EXPECT_EQ(sketch.links[0].size(), 2u);  // J1, J5
  for (std::size_t l = 1; l < 5; ++l) EXPECT_EQ(sketch.links[l].size(), 2u) << l;
  EXPECT_EQ(sketch.loads[0], sketch.end_effector);  // the load sits at Q
  std::vector<Vec2> pose;
  PathKinematics walk(model);
  const VecX q = testing::five_bar_start_q();
  sketch_positions(model, sketch, q, pose, walk);
  // The loop closes in the drawing: both ends of every joint coincide.
  for (const Joint& joint : model.joints) {
    const Vec2 a = link_point_position(model, joint.parent, joint.parent_point, q, walk);
    const Vec2 b = link_point_position(model, joint.child, joint.child_point, q, walk);
    EXPECT_LT((a - b).norm(), 1e-7) << joint.name;
  }
  EXPECT_LT((pose[sketch.end_effector] - end_effector_position(model, q, walk)).norm(), 1e-12);
}

TEST(MotionFigures, PlotsFollowTheSamples) {
  const Fixture& f = fixture();
  const MotionFigures m = describe_motion(f.problem, f.trajectory);
  const std::size_t n = f.trajectory.samples.size();
  ASSERT_EQ(m.t.size(), n);
  ASSERT_EQ(m.poses.size(), n);
  ASSERT_EQ(m.plots.size(), kPlotKinds.size() - 1);  // no clearance: the throw checks no pairs
  for (std::size_t i = 0; i < m.plots.size(); ++i) EXPECT_EQ(m.plots[i].kind, kPlotKinds[i]);
  const TimePlot& torques = m.plots[0];
  ASSERT_EQ(torques.series.size(), 2u);
  EXPECT_EQ(torques.limits, (std::vector<double>{-15.0, 15.0}));
  EXPECT_DOUBLE_EQ(torques.series[0].values[n / 2], 3.0);
  EXPECT_DOUBLE_EQ(m.plots[1].band, f.problem.avoidance.margin);
  DynamicsData data(f.problem.model);
  const Sample& s = f.trajectory.samples[n / 2];
  EXPECT_NEAR(m.plots[1].series[0].values[n / 2], singularity_function(f.problem.model, s.q, data), 1e-12);
  const TimePlot& energy = m.plots[3];
  EXPECT_NEAR(energy.series[0].values[n / 2], energy.series[1].values[n / 2] + energy.series[2].values[n / 2], 1e-9);
  EXPECT_EQ(m.modes[0], working_mode(f.problem.model, f.problem.start_q));
  // Goal velocity arrow: the reference's Q velocity at the goal, (-9.5, 2.0) m/s.
  EXPECT_NEAR(m.goal_velocity.x(), -9.5, 1e-3);
  EXPECT_NEAR(m.goal_velocity.y(), 2.0, 1e-3);
}

TEST(MotionFigures, TrajectoryOfAnotherModelIsAnInputError) {
  const Fixture& f = fixture();
  const Problem lift = testing::shipped_problem("four_bar_lift");
  EXPECT_THROW(describe_motion(lift, f.trajectory), InputError);
}

TEST(Page, SelfContainedWithEveryMovingPartAndLocus) {
  const Fixture& f = fixture();
  const MotionFigures m = describe_motion(f.problem, f.trajectory);
  const CheckReport check = check_trajectory(f.problem, f.trajectory);
  const std::string page = render_page_html(f.problem, f.trajectory, nullptr, m, f.workspace, check);
  EXPECT_EQ(page.find("http"), std::string::npos);            // nothing to fetch
  EXPECT_EQ(page.find("<!--KINOATLAS:"), std::string::npos);  // every slot filled
  EXPECT_EQ(count(page, "<script"), 3u);                      // error counter, data, script: none external
  for (int l = 1; l <= 4; ++l) EXPECT_NE(page.find("id=\"pose-link-" + std::to_string(l) + "\""), std::string::npos);
  for (int j = 0; j < 5; ++j) EXPECT_NE(page.find("id=\"pose-joint-" + std::to_string(j) + "\""), std::string::npos);
  for (int mode = 0; mode < 4; ++mode)
    EXPECT_NE(page.find("id=\"locus-" + std::to_string(mode) + "\""), std::string::npos);
  for (const TimePlot& plot : m.plots) EXPECT_NE(page.find("id=\"cursor-" + plot.kind + "\""), std::string::npos);
  EXPECT_EQ(page.find("id=\"cursor-clearance\""), std::string::npos);
  EXPECT_NE(page.find("kinoatlas check"), std::string::npos);
}

// A motion beside (the seed of an optimized one): every plot gains its
// series on its own, longer, time axis, dashed; the scene its end-effector
// path; the cursor still spans the page's motion.
TEST(Page, AMotionBesideIsDrawnDashedOnItsOwnTimes) {
  const Fixture& f = fixture();
  const Trajectory longer = motion_from_start(f.problem, Vec2(-2.0, 1.0), 1.0);
  const MotionFigures other = describe_motion(f.problem, longer);
  MotionFigures m = describe_motion(f.problem, f.trajectory);
  add_beside(m, other);
  ASSERT_EQ(m.beside_trace.size(), longer.samples.size());
  EXPECT_EQ(m.beside_trace.back(), other.poses.back()[other.sketch.end_effector]);
  for (std::size_t i = 0; i < m.plots.size(); ++i) {
    const TimePlot& plot = m.plots[i];
    const std::size_t own = other.plots[i].series.size();
    ASSERT_EQ(plot.series.size(), 2 * own) << plot.kind;
    for (std::size_t s = own; s < plot.series.size(); ++s) {
      EXPECT_TRUE(plot.series[s].beside);
      EXPECT_EQ(plot.series[s].t, other.t);
      EXPECT_EQ(plot.series[s].values, other.plots[i].series[s - own].values);
    }
    const std::string svg = render_plot_svg(m, plot.kind, "--plot");
    EXPECT_NE(svg.find(">1</text>"), std::string::npos) << plot.kind;  // the time axis to 1 s, the longer end
    EXPECT_EQ(count(svg, "class=\"beside\""), own) << plot.kind;
  }
  const CheckReport check = check_trajectory(f.problem, f.trajectory);
  const std::string page = render_page_html(f.problem, f.trajectory, nullptr, m, f.workspace, check);
  std::size_t series = 0;
  for (const TimePlot& plot : other.plots) series += plot.series.size();
  EXPECT_EQ(count(page, "class=\"beside\""), series + 1);  // and the path in the scene
  // The cursor spans the page's motion: 0.6 of the axis' 1 s.
  auto cursor = [](const std::string& html) {
    const std::size_t at = html.find('{', html.find("\"cursor\":"));
    return nlohmann::json::parse(html.substr(at, html.find('}', at) - at + 1));
  };
  const auto alone = cursor(
      render_page_html(f.problem, f.trajectory, nullptr, describe_motion(f.problem, f.trajectory), f.workspace, check));
  const auto beside = cursor(page);
  const double left = alone["left"], right = alone["right"];
  EXPECT_DOUBLE_EQ(beside["left"].get<double>(), left);
  EXPECT_NEAR(beside["right"].get<double>(),
              left + f.trajectory.samples.back().t / longer.samples.back().t * (right - left), 1e-3);
  // A motion of another model is refused, naming its file.
  Problem lift = testing::shipped_problem("four_bar_lift");
  RenderSettings settings;
  settings.samples = 1000;
  settings.beside = &f.trajectory;
  EXPECT_THROW(render_figure(lift, motion_from_start(lift, VecX::Constant(1, 1.0), 0.1), nullptr, ".html", settings),
               InputError);
}

TEST(Strip, OnePanelPerFrameWithItsModesLocus) {
  const Fixture& f = fixture();
  const MotionFigures m = describe_motion(f.problem, f.trajectory);
  const std::string svg = render_strip_svg(f.problem, m, f.workspace, 5);
  EXPECT_EQ(count(svg, "<svg x="), 5u);
  EXPECT_EQ(count(svg, "t = "), 5u);
  EXPECT_EQ(count(svg, "mode q2"), 5u);
  EXPECT_THROW(render_strip_svg(f.problem, m, f.workspace, 0), InputError);
}

TEST(Plot, KnownKindsOnlyAndLimitsDrawn) {
  const Fixture& f = fixture();
  const MotionFigures m = describe_motion(f.problem, f.trajectory);
  const std::string svg = render_plot_svg(m, "torques", "--plot");
  EXPECT_EQ(count(svg, "stroke-dasharray=\"5 3\""), 2u);  // +-15 N m
  EXPECT_NE(svg.find("u q1"), std::string::npos);
  EXPECT_THROW(render_plot_svg(m, "torque", "--plot"), InputError);
}

TEST(WorkspaceFigure, TwoPanelsAndALegendEntryPerMode) {
  const Fixture& f = fixture();
  const std::string svg = render_workspace_svg(f.problem.model, f.workspace);
  EXPECT_EQ(count(svg, "<svg x="), 2u);
  for (const char* label : {"q2- q4-", "q2+ q4-", "q2- q4+", "q2+ q4+"}) EXPECT_NE(svg.find(label), std::string::npos);
}

}  // namespace
}  // namespace kinoatlas

namespace kinoatlas {
namespace {

TEST(Figures, ObstaclesLinkShapesAndTheClearancePlot) {
  const Fixture& f = fixture();
  Problem p = f.problem;
  p.obstacles = {{"crate", box(Vec3(-1.2, -1.0, 0.0), Vec3(0.2, 0.2, 1.0), 0.0)}};
  const MotionFigures m = describe_motion(p, f.trajectory);
  ASSERT_EQ(m.plots.back().kind, "clearance");
  EXPECT_EQ(m.plots.back().limits, std::vector<double>{0.005});
  const std::size_t k = f.trajectory.samples.size() / 2;
  const VecX& q = f.trajectory.samples[k].q;
  CollisionChecker checker(p.model, p.obstacles, p.collisions);
  EXPECT_DOUBLE_EQ(m.plots.back().series[0].values[k], checker.distance(q).distance);
  // Link frames: link3's origin is elbow A, its angle phi3 = -(q1 + q2) (axes -z).
  PathKinematics walk(p.model);
  const Vec2 a = link_point_position(p.model, 2, Vec3::Zero(), q, walk);
  EXPECT_LT((m.link_frames[k][2].head<2>() - a).norm(), 1e-12);
  EXPECT_NEAR(std::remainder(m.link_frames[k][2].z() + q[0] + q[1], 2 * std::numbers::pi), 0.0, 1e-12);
  const CheckReport check = check_trajectory(p, f.trajectory);
  EXPECT_TRUE(check.checks_collisions);
  const std::string page = render_page_html(p, f.trajectory, nullptr, m, f.workspace, check);
  for (int l = 1; l <= 4; ++l) EXPECT_NE(page.find("id=\"pose-shapes-" + std::to_string(l) + "\""), std::string::npos);
  EXPECT_NE(page.find("<title>crate</title>"), std::string::npos);
  EXPECT_NE(page.find("id=\"cursor-clearance\""), std::string::npos);
  EXPECT_NE(render_plot_svg(m, "clearance", "--plot").find("Least distance"), std::string::npos);
  EXPECT_NE(render_strip_svg(p, m, f.workspace, 2).find("<title>crate</title>"), std::string::npos);
  // Without pairs there is no clearance to plot.
  EXPECT_THROW(render_plot_svg(describe_motion(f.problem, f.trajectory), "clearance", "--plot"), InputError);
}

}  // namespace
}  // namespace kinoatlas

namespace kinoatlas {
namespace {

// The Delta pushed from its start for 0.25 s: its 3-D figures.
struct SpatialFixture {
  Problem problem = testing::shipped_problem("delta_pick_place");
  Trajectory trajectory = motion_from_start(problem, Vec3(3.0, -2.0, 1.0), 0.25);
};

const SpatialFixture& spatial_fixture() {
  static const SpatialFixture f;
  return f;
}

TEST(SpatialFigures, PosesCloseEveryJointAndThePlatformNeverTurns) {
  const SpatialFixture& f = spatial_fixture();
  const Model& model = f.problem.model;
  const MotionFigures m = describe_motion(f.problem, f.trajectory);
  ASSERT_TRUE(m.spatial);
  EXPECT_TRUE(m.poses.empty());  // nothing planar
  const std::size_t n = f.trajectory.samples.size();
  ASSERT_EQ(m.spatial->poses.size(), n);
  ASSERT_EQ(m.plots.size(), kPlotKinds.size());  // the Delta checks collision pairs
  SpatialPathKinematics walk(model);
  const int platform = model.link_index("platform");
  for (std::size_t k : {std::size_t{0}, n / 2, n - 1}) {
    const VecX& q = f.trajectory.samples[k].q;
    // Both ends of every joint at one point: the drawing closes the loops.
    for (const Joint& joint : model.joints) {
      walk_spatial_path(model, model.link_paths[joint.parent], joint.parent_point, q, nullptr, walk);
      const Vec3 a = walk.point;
      walk_spatial_path(model, model.link_paths[joint.child], joint.child_point, q, nullptr, walk);
      EXPECT_LT((a - walk.point).norm(), 1e-6) << joint.name;
    }
    // The end effector is the platform's origin; the platform only translates.
    const SpatialMotion::Frame& frame = m.spatial->link_frames[k][platform];
    EXPECT_LT((m.spatial->poses[k][m.sketch.end_effector] - frame.position).norm(), 1e-12);
    EXPECT_LT(frame.rotation.angularDistance(Eigen::Quaterniond::Identity()), 1e-6) << k;
  }
  // The goal is at rest: no velocity arrow.
  EXPECT_LT(m.spatial->goal_velocity.norm(), 1e-9);
}

TEST(SpatialFigures, PageInlinesThreeAndItsDataFollowTheSamples) {
  const SpatialFixture& f = spatial_fixture();
  const MotionFigures m = describe_motion(f.problem, f.trajectory);
  const std::string page = render_figure(f.problem, f.trajectory, nullptr, ".html");
  EXPECT_EQ(page.find("<!--KINOATLAS:"), std::string::npos);  // every slot filled
  EXPECT_EQ(count(page, "<script"), 3u);                      // error counter, data, scripts: none external
  EXPECT_NE(page.find("OrbitControls"), std::string::npos);
  EXPECT_NE(page.find("id=\"scene3d\""), std::string::npos);
  for (const TimePlot& plot : m.plots) EXPECT_NE(page.find("id=\"cursor-" + plot.kind + "\""), std::string::npos);
  const std::string open = "<script type=\"application/json\" id=\"data\">";
  const std::size_t from = page.find(open) + open.size();
  const nlohmann::json data = nlohmann::json::parse(page.substr(from, page.find("</script>", from) - from));
  const std::size_t n = f.trajectory.samples.size();
  ASSERT_EQ(data["frames"]["points"].size(), n);
  EXPECT_EQ(data["frames"]["points"][0].size(), 3 * m.sketch.points.size());
  ASSERT_EQ(data["sketch"]["shaped"].size(), 1u);  // the platform
  EXPECT_EQ(data["frames"]["links"][n - 1].size(), 7u);
  // Its plate and load, then the seven obstacles.
  ASSERT_EQ(data["shapes"].size(), 2u + f.problem.obstacles.size());
  EXPECT_EQ(data["shapes"][2]["owner"], -1);
  EXPECT_EQ(data["shapes"][2]["kind"], "box");
  EXPECT_EQ(data["shapes"][2]["colour"], "#888888");
  // The platform's shapes in the colour the strip gives them.
  const std::string platform_colour = data["shapes"][0]["colour"];
  EXPECT_NE(
      render_figure(f.problem, f.trajectory, nullptr, ".svg", {1, 200000}).find("fill=\"" + platform_colour + "\""),
      std::string::npos);
  const Vec3 last = m.spatial->poses[n - 1][m.sketch.end_effector];
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(data["frames"]["points"][n - 1][3 * m.sketch.end_effector + i].get<double>(), last[i], 1e-4);
}

TEST(SpatialFigures, StripHasAPanelPerFrameAndNamesTheObstacles) {
  const SpatialFixture& f = spatial_fixture();
  const std::string svg = render_figure(f.problem, f.trajectory, nullptr, ".svg", {4, 200000});
  EXPECT_EQ(count(svg, "<svg x="), 4u);
  EXPECT_EQ(count(svg, "t = "), 4u);
  // Seven obstacles and the platform's two shapes in each panel.
  EXPECT_EQ(count(svg, "<polygon"), 4u * 9u);
  EXPECT_EQ(count(svg, "<title>box_floor</title>"), 4u);
}

}  // namespace
}  // namespace kinoatlas
