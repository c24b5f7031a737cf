// The figures of a motion (figures.hpp): what they contain, not how they look
// (the browser test, tests/browser_test.sh, looks at them).
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/view/figures.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

namespace kinoatlas {
namespace {

struct Fixture {
  Problem problem = load_problem(testing::source_path("problems/five_bar_throw.yaml"));
  Trajectory trajectory;
  ReachableRegion workspace;
  Fixture() {
    SimulationRequest request;
    request.q0 = problem.start_q;
    request.v0 = problem.start_v;
    request.u = Vec2(3.0, -2.0);
    request.duration = 0.6;
    trajectory = simulate(problem.model, request).trajectory;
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
  EXPECT_EQ(sketch.loads.size(), 1u);   // the weight at Q
  ASSERT_EQ(sketch.links.size(), 5u);   // base and four links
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
  ASSERT_EQ(m.plots.size(), kPlotKinds.size());
  for (std::size_t i = 0; i < kPlotKinds.size(); ++i) EXPECT_EQ(m.plots[i].kind, kPlotKinds[i]);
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
  const Problem lift = load_problem(testing::source_path("problems/four_bar_lift.yaml"));
  EXPECT_THROW(describe_motion(lift, f.trajectory), InputError);
}

TEST(Page, SelfContainedWithEveryMovingPartAndLocus) {
  const Fixture& f = fixture();
  const MotionFigures m = describe_motion(f.problem, f.trajectory);
  const CheckReport check = check_trajectory(f.problem, f.trajectory);
  const std::string page = render_page_html(f.problem, f.trajectory, nullptr, m, f.workspace, check);
  EXPECT_EQ(page.find("http"), std::string::npos);  // nothing to fetch
  EXPECT_EQ(page.find("<!--KINOATLAS:"), std::string::npos);  // every slot filled
  EXPECT_EQ(count(page, "<script"), 3u);  // error counter, data, script: none external
  for (int l = 1; l <= 4; ++l) EXPECT_NE(page.find("id=\"pose-link-" + std::to_string(l) + "\""), std::string::npos);
  for (int j = 0; j < 5; ++j) EXPECT_NE(page.find("id=\"pose-joint-" + std::to_string(j) + "\""), std::string::npos);
  for (int mode = 0; mode < 4; ++mode) EXPECT_NE(page.find("id=\"locus-" + std::to_string(mode) + "\""), std::string::npos);
  for (const std::string& kind : kPlotKinds) EXPECT_NE(page.find("id=\"cursor-" + kind + "\""), std::string::npos);
  EXPECT_NE(page.find("kinoatlas check"), std::string::npos);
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
