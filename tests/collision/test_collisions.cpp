// Collision geometry: FCL's distances against closed forms, the
// approach-speed bound against finite differences and brute force, the
// integrator's continuous safety against a fine independent re-simulation,
// the pairs' rules, and an obstacle the planner must go around.
#include "test_support.hpp"

#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/manifold/integrator.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>
#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/planning/problem_io.hpp>

#include <gtest/gtest.h>
#include <fmt/format.h>

#include <algorithm>

#include <cmath>
#include <numbers>

namespace kinoatlas {
namespace {

using std::numbers::pi;

Vec2 world_point(const Model& model, const std::string& link, const Vec2& local, const VecX& q) {
  PathKinematics walk(model);
  return link_point_position(model, model.link_index(link), Vec3(local.x(), local.y(), 0.0), q, walk);
}

double point_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const double s = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (p - (a + s * (b - a))).norm();
}

// The distance from p to a box of edge lengths `size` turned by `angle` about `centre`.
double point_box(const Vec2& p, const Vec2& centre, const Vec2& size, double angle) {
  const Vec2 local = Eigen::Rotation2Dd(-angle) * (p - centre);
  return (local.cwiseAbs() - 0.5 * size).cwiseMax(0.0).norm();
}

// Five-bar points at q: J1, A, Q, B, J5 (the ends of its four capsules).
std::vector<Vec2> five_bar_points(const Model& m, const VecX& q) {
  return {world_point(m, "link2", {0, 0}, q), world_point(m, "link2", {1.14, 0}, q),
          world_point(m, "link3", {0.9, 0}, q), world_point(m, "link4", {0.9, 0}, q),
          world_point(m, "link5", {1.14, 0}, q)};
}

TEST(CollisionGeometry, ModelFileGivesTheFiveBarItsCapsulesAndTheWeightsBall) {
  const Model m = testing::shipped_model("five_bar");
  const Link& link3 = m.links[m.link_index("link3")];
  ASSERT_EQ(link3.shapes.size(), 2u);
  EXPECT_EQ(link3.shapes[0].kind, ShapeKind::capsule);
  EXPECT_NEAR(link3.shapes[0].length, 0.9, 1e-15);
  EXPECT_NEAR(link3.shapes[0].radius, 0.02, 1e-15);
  EXPECT_EQ(link3.shapes[1].kind, ShapeKind::sphere);
  EXPECT_NEAR(link3.shapes[1].radius, 0.2, 1e-15);
  EXPECT_TRUE(link3.shapes[1].center().isApprox(Vec3(0.9, 0, 0)));
  for (const char* name : {"link2", "link4", "link5"}) EXPECT_EQ(m.links[m.link_index(name)].shapes.size(), 1u);
}

TEST(CollisionChecker, DistancesToBallsAreThoseToTheLinkSegments) {
  const Model m = testing::shipped_model("five_bar");
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const VecX q = testing::random_configuration(m, testing::five_bar_start_q(), rng, 1.0);
    const std::vector<Vec2> p = five_bar_points(m, q);
    const Vec2 centre(std::uniform_real_distribution<double>(-2.5, 3.0)(rng),
                      std::uniform_real_distribution<double>(-2.5, 2.5)(rng));
    const std::vector<Obstacle> obstacles{{"ball", sphere(Vec3(centre.x(), centre.y(), 0.0), 0.1)}};
    double expected = (centre - p[2]).norm() - 0.2 - 0.1;  // the weight
    for (int k = 0; k < 4; ++k) expected = std::min(expected, point_segment(centre, p[k], p[k + 1]) - 0.02 - 0.1);
    CollisionChecker checker(m, obstacles, {});
    const Clearance c = checker.distance(q);
    EXPECT_NEAR(c.distance, std::max(expected, 0.0), 1e-6) << "trial " << trial;
  }
}

TEST(CollisionChecker, DistanceOfTheWeightToATurnedBoxIsTheClosedForm) {
  const Model m = testing::shipped_model("five_bar");
  const VecX q = testing::five_bar_start_q();
  const std::vector<Vec2> p = five_bar_points(m, q);
  // Beyond Q along A -> Q, so the ball of the weight is nearest.
  const Vec2 centre = p[2] + 0.5 * (p[2] - p[1]).normalized();
  for (double angle : {0.0, 0.3, 1.1}) {
    const std::vector<Obstacle> obstacles{{"crate", box(Vec3(centre.x(), centre.y(), 0), Vec3(0.1, 0.2, 1.0), angle)}};
    CollisionSettings settings;
    settings.check = std::vector<NamePair>{{"link3", "crate"}};
    CollisionChecker checker(m, obstacles, settings);
    const Clearance c = checker.distance(q);
    EXPECT_NEAR(c.distance, point_box(p[2], centre, {0.1, 0.2}, angle) - 0.2, 1e-6) << angle;
    EXPECT_EQ(checker.pair_label(c.pair), "link 'link3' and obstacle 'crate'");
  }
}

TEST(CollisionChecker, OverlapIsZeroAndNoPairsIsInfinity) {
  const Model m = testing::shipped_model("five_bar");
  const VecX q = testing::five_bar_start_q();
  const Vec2 weight = five_bar_points(m, q)[2];
  const std::vector<Obstacle> on_it{{"ball", sphere(Vec3(weight.x(), weight.y(), 0), 0.05)}};
  CollisionChecker touching(m, on_it, {});
  EXPECT_EQ(touching.distance(q).distance, 0.0);
  CollisionChecker none(m, {}, {});
  EXPECT_FALSE(none.active());
  EXPECT_TRUE(std::isinf(none.distance(q).distance));
}

// Each pair's distance is the least over its shapes (their minimum is the
// checker's distance), and its gradient in q from the witness points is
// that of central differences, planar and spatial, with link pairs too.
void expect_pair_gradients_are_differences(const Problem& problem, std::mt19937& rng, double spread) {
  CollisionChecker checker(problem.model, problem.obstacles, problem.collisions);
  const int pairs = static_cast<int>(checker.pairs().size()), nq = problem.model.nq();
  ASSERT_GT(pairs, 0);
  std::vector<int> all(pairs);
  for (int i = 0; i < pairs; ++i) all[i] = i;
  VecX d(pairs), plus(pairs), minus(pairs);
  MatX gradients;
  int separated = 0;
  for (int trial = 0; trial < 10; ++trial) {
    VecX q = testing::random_configuration(problem.model, problem.start_q, rng, spread);
    checker.pair_distances(q, all, d, &gradients);
    ASSERT_EQ(gradients.rows(), pairs);
    // The same up to the checker's GJK tolerance (1e-6 of the distance; the pairs' is 1e-12).
    EXPECT_NEAR(d.minCoeff(), checker.distance(q).distance, 2e-6 * (1.0 + d.minCoeff())) << "trial " << trial;
    for (int c = 0; c < nq; ++c) {
      const double h = 1e-5, saved = q[c];
      q[c] = saved + h;
      checker.pair_distances(q, all, plus, nullptr);
      q[c] = saved - h;
      checker.pair_distances(q, all, minus, nullptr);
      q[c] = saved;
      for (int i = 0; i < pairs; ++i) {
        if (!(std::min({d[i], plus[i], minus[i]}) > 1e-3)) continue;  // separated around q
        ++separated;
        EXPECT_NEAR(gradients(i, c), (plus[i] - minus[i]) / (2 * h), 1e-5)
            << checker.pair_label(checker.pairs()[i]) << ", q" << c << ", trial " << trial;
      }
    }
  }
  EXPECT_GT(separated, 10 * nq);
}

TEST(CollisionChecker, PairDistanceGradientsAreCentralDifferences) {
  std::mt19937 rng(11);
  Problem crate = testing::shipped_problem("five_bar_throw_obstacle");
  expect_pair_gradients_are_differences(crate, rng, 1.0);
  crate.collisions.check = std::vector<NamePair>{{"link2", "link4"}, {"link3", "crate"}, {"link5", "link3"}};
  expect_pair_gradients_are_differences(crate, rng, 1.0);
  // In space, a ball on the platform against the boxes: FCL's distance of a
  // sphere and a box is its closed form (GJK's between boxes and a cylinder
  // scatters by about 1e-6 m, too much for a difference of 1e-5 rad).
  Problem delta = testing::shipped_problem("delta_pick_place");
  delta.model.links[delta.model.link_index("platform")].shapes = {sphere(Vec3(0.0, 0.03, -0.1), 0.12)};
  expect_pair_gradients_are_differences(delta, rng, 0.3);
}

// Where two shapes overlap the distance is 0 and its gradient still points
// apart: steps along it separate every pair.
TEST(CollisionChecker, OverlapGradientPointsApart) {
  const Model m = testing::shipped_model("five_bar");
  VecX q = testing::five_bar_start_q();
  const Vec2 weight = five_bar_points(m, q)[2];
  const std::vector<Obstacle> on_it{{"ball", sphere(Vec3(weight.x() + 0.01, weight.y(), 0), 0.05)}};
  CollisionChecker checker(m, on_it, {});
  std::vector<int> all(checker.pairs().size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  VecX d(all.size());
  MatX gradients;
  checker.pair_distances(q, all, d, &gradients);
  EXPECT_EQ(d.minCoeff(), 0.0);
  int steps = 0;
  for (; d.minCoeff() <= 0.0 && steps < 100; ++steps) {
    Eigen::Index closest = 0;
    d.minCoeff(&closest);
    const VecX direction = gradients.row(closest).transpose();
    ASSERT_GT(direction.norm(), 0.0);
    q += 0.01 * direction.normalized();
    checker.pair_distances(q, all, d, &gradients);
  }
  EXPECT_GT(d.minCoeff(), 0.0) << "after " << steps << " steps";
}

// Many obstacles: the checked pairs are kept as pairs, not as a table of
// every entity against every other (47,000 obstacles overflowed an int
// there): 60,000 far-away balls beside one near ball give the near ball's
// distance. More than kMaxObstacles is refused, naming the list.
TEST(CollisionChecker, ManyObstaclesKeepTheirPairsWithoutASquareTable) {
  const Model m = testing::shipped_model("five_bar");
  const VecX q = testing::five_bar_start_q();
  const Vec2 weight = five_bar_points(m, q)[2];
  std::vector<Obstacle> many{{"near", sphere(Vec3(weight.x() + 0.5, weight.y(), 0), 0.05)}};
  CollisionChecker one(m, many, {});
  const double near = one.distance(q).distance;
  for (int i = 0; i < 60000; ++i)
    many.push_back({fmt::format("far{}", i), sphere(Vec3(100.0 + 0.01 * i, 50.0, 0), 0.001)});
  CollisionChecker checker(m, many, {});
  EXPECT_EQ(checker.distance(q).distance, near);
  EXPECT_EQ(checker.pairs().size(), one.pairs().size() + 60000 * (one.pairs().size()));

  Problem p = testing::shipped_problem("five_bar_throw_obstacle");
  p.obstacles.resize(kMaxObstacles + 1, p.obstacles.front());
  try {
    validate_problem(p);
    ADD_FAILURE() << "accepted " << p.obstacles.size() << " obstacles";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("obstacles: 100001 obstacles, more than the 100000"), std::string::npos)
        << e.what();
  }
}

TEST(CollisionPairs, DefaultIsEveryLinkWithShapesAgainstEveryObstacle) {
  const Model m = testing::shipped_model("five_bar");
  const std::vector<Obstacle> obstacles{{"a", sphere(Vec3(5, 0, 0), 0.1)}, {"b", sphere(Vec3(-5, 0, 0), 0.1)}};
  EXPECT_EQ(checked_pairs(m, obstacles, {}).size(), 8u);  // links 2-5 x 2; the base has no shapes
  CollisionSettings s;
  s.ignore = {{"b", "link4"}};
  EXPECT_EQ(checked_pairs(m, obstacles, s).size(), 7u);
  s.check = std::vector<NamePair>{{"link2", "link4"}, {"link4", "link2"}, {"link3", "a"}};
  EXPECT_EQ(checked_pairs(m, obstacles, s).size(), 2u);  // a pair listed twice is one
}

TEST(CollisionPairs, RulesOfWhatCanBeChecked) {
  const Model m = testing::shipped_model("five_bar");
  const std::vector<Obstacle> obstacles{{"a", sphere(Vec3(5, 0, 0), 0.1)}, {"b", sphere(Vec3(-5, 0, 0), 0.1)}};
  auto why = [&](const NamePair& p, bool checked = true) { return pair_problem(m, obstacles, p, checked); };
  EXPECT_EQ(why({"link2", "link4"}), "");
  EXPECT_EQ(why({"link2", "a"}), "");
  EXPECT_NE(why({"link2", "nothing"}).find("unknown link or obstacle 'nothing'"), std::string::npos);
  EXPECT_NE(why({"link3", "link3"}).find("with itself"), std::string::npos);
  EXPECT_NE(why({"a", "b"}).find("both fixed"), std::string::npos);
  EXPECT_NE(why({"base", "link3"}).find("no shapes"), std::string::npos);
  EXPECT_NE(why({"link2", "link3"}).find("jointed neighbours (joint 'q2')"), std::string::npos);
  EXPECT_EQ(why({"link2", "link3"}, false), "");  // ignoring a pair that is never checked is harmless
  EXPECT_NE(why({"link2", "x"}, false).find("unknown"), std::string::npos);
}

// d(distance)/dt never exceeds the approach speed: by finite differences
// along the motion and by brute force over points of the shapes.
TEST(CollisionChecker, ApproachSpeedBoundsHowFastDistancesChange) {
  const Model m = testing::shipped_model("five_bar");
  std::mt19937 rng(7);
  CollisionSettings settings;
  settings.check = std::vector<NamePair>{{"link2", "link4"}, {"link3", "ball"}, {"link5", "ball"}};
  int bounded_tightly = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const VecX q = testing::random_configuration(m, testing::five_bar_start_q(), rng, 1.0);
    const VecX v = testing::random_tangent_velocity(m, q, rng, 5.0);
    const std::vector<Vec2> p = five_bar_points(m, q);
    const Vec2 c = p[2] + Vec2(0.6, 0.3);
    const std::vector<Obstacle> obstacles{{"ball", sphere(Vec3(c.x(), c.y(), 0), 0.1)}};
    CollisionChecker checker(m, obstacles, settings);
    const double bound = checker.approach_speed(q, v);
    const double h = 1e-6;
    const double rate = (checker.distance(q + h * v).distance - checker.distance(q - h * v).distance) / (2 * h);
    EXPECT_LE(std::abs(rate), bound * (1 + 1e-6)) << "trial " << trial;
    if (std::abs(rate) > 0.2 * bound) ++bounded_tightly;
    // Brute force: the fastest point of link5's capsule (from B to J5) and the weight.
    double fastest = 0.0;
    for (double s = 0.0; s <= 1.0; s += 0.05) {
      const Vec2 local(1.14 * s, 0.0);
      const Vec2 rate5 =
          (world_point(m, "link5", local, q + h * v) - world_point(m, "link5", local, q - h * v)) / (2 * h);
      fastest = std::max(fastest, rate5.norm() + 0.02 * std::abs(v.sum() - v[4]));
    }
    EXPECT_LE(fastest, bound * (1 + 1e-6));
  }
  EXPECT_GE(bounded_tightly, 5);  // the bound is not vacuous
}

// A pendulum with a bob of 0.05 m, released horizontally towards a post.
struct Swing {
  Swing() : model(testing::shipped_model("pendulum")) {
    Link& rod = model.links[model.link_index("rod")];
    rod.shapes = {capsule(Vec3(0, 0, 0), Vec3(0, -1, 0), 0.01), sphere(Vec3(0, -1, 0), 0.05)};
    // The bob passes (-sin 40deg, -cos 40deg) on its way up the left side.
    obstacles = {{"post", cylinder(Vec3(-std::sin(0.7), -std::cos(0.7), 0), Vec3::UnitZ(), 0.01,
                                   1.0)}};  // thinner than a long step
    settings.clearance = 0.01;
  }
  Model model;
  std::vector<Obstacle> obstacles;
  CollisionSettings settings;
};

TEST(ContinuousSafety, IntegrationStopsShortOfTheClearanceAndNeverSweepsThrough) {
  Swing swing;
  const StateManifold manifold(swing.model, {false, 0.054});
  Atlas atlas(manifold, {});
  CollisionChecker checker(swing.model, swing.obstacles, swing.settings);
  const VecX u = VecX::Zero(1);
  for (double step : {0.01, 0.05, 0.1}) {  // also with steps that would jump over the post
    LocalIntegrator integrator(atlas, {IntegrationMethod::rk4, step, 0.0}, &checker);
    ManifoldState state{manifold.compose(VecX::Constant(1, pi / 2), VecX::Zero(1)), -1};
    double elapsed = 0.0, least = 1e9;
    const StepStatus status = integrator.integrate(state, u, 2.0, elapsed, [&](double, const ManifoldState& s) {
      least = std::min(least, checker.distance(VecX(s.x.head(1))).distance);
    });
    EXPECT_EQ(status, StepStatus::collision) << step;
    EXPECT_GE(least, swing.settings.clearance);
    EXPECT_LT(checker.distance(VecX(state.x.head(1))).distance, swing.settings.clearance + 0.01);  // stopped close
    // Independently, at 10 us steps: the motion up to the stop keeps the
    // clearance to first order in the step (the check's tolerance, 1e-4 m,
    // is for the rest: 5e-5 m here with 0.1 s steps)...
    ProjectedRk4 rk4(swing.model);
    VecX q = VecX::Constant(1, pi / 2), v = VecX::Zero(1);
    double fine_least = 1e9, t = 0.0;
    for (; t < elapsed; t += 1e-5) {
      rk4.step(swing.model, q, v, u, 1e-5);
      fine_least = std::min(fine_least, checker.distance(q).distance);
    }
    EXPECT_GE(fine_least, swing.settings.clearance - CheckTolerances{}.clearance) << step;
    // ... and going on would hit the post.
    for (; t < 2.0 && checker.distance(q).distance > 0.0; t += 1e-5) rk4.step(swing.model, q, v, u, 1e-5);
    EXPECT_LT(t, 2.0);
  }
}

}  // namespace
}  // namespace kinoatlas

namespace kinoatlas {
namespace {

// Bad geometry and pairs: one line naming file, line and field.
class CollisionInput : public ::testing::Test {
 protected:
  static std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? text : text.replace(at, from.size(), to);
  }
  static int line_of(const std::string& text, const std::string& needle) {
    const auto at = text.find(needle);
    return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  }
  template <typename Read>
  static std::string error_of(Read read) {
    try {
      read();
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "accepted";
    return "";
  }
  // The model file changed from `from` to `to`; expects an error at the line of `to`.
  void expect_model_error(const std::string& from, const std::string& to, const std::string& field,
                          const std::string& message) {
    const std::string text = replaced(testing::read_text(testing::source_path("models/five_bar.yaml")), from, to);
    const std::string what = error_of([&] { parse_model(text, "five_bar.yaml"); });
    EXPECT_NE(what.find(fmt::format("five_bar.yaml:{}: {}", line_of(text, to), field)), std::string::npos) << what;
    EXPECT_NE(what.find(message), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  // The obstacle problem changed; expects an error at the line of `at` (default: of `to`).
  void expect_problem_error(const std::string& from, const std::string& to, const std::string& field,
                            const std::string& message, const std::string& at = "") {
    std::string text = testing::read_text(testing::source_path("problems/five_bar_throw_obstacle.yaml"));
    text = replaced(replaced(text, "model: ../models/", "model: " + testing::source_path("models/")), from, to);
    const std::string what = error_of([&] { parse_problem(text, "obstacle.yaml", ""); });
    const int line = line_of(text, at.empty() ? to : at);
    EXPECT_NE(what.find(fmt::format("obstacle.yaml:{}: {}", line, field)), std::string::npos) << what;
    EXPECT_NE(what.find(message), std::string::npos) << what;
  }
};

const std::string kWeight = "{shape: sphere, center: Q, radius: 0.2}";
const std::string kCrate = "{name: crate, shape: box, center: [-1.2, -1.0], size: [0.2, 0.2]}";

TEST_F(CollisionInput, NegativeOrZeroRadius) {
  expect_model_error(kWeight, "{shape: sphere, center: Q, radius: -0.2}", "links[1].shapes[1].radius", "at least");
  expect_model_error(kWeight, "{shape: sphere, center: Q, radius: 0}", "links[1].shapes[1].radius", "at least");
  expect_problem_error(kCrate, "{name: crate, shape: cylinder, center: [-1.2, -1.0], radius: 0, length: 1}",
                       "obstacles[0].radius", "at least");
}

TEST_F(CollisionInput, NegativeOrZeroSize) {
  expect_problem_error(kCrate, "{name: crate, shape: box, center: [-1.2, -1.0], size: [0.2, -0.2]}",
                       "obstacles[0].size[1]", "at least");
  expect_problem_error(kCrate, "{name: crate, shape: box, center: [-1.2, -1.0], size: [0, 0.2]}",
                       "obstacles[0].size[0]", "at least");
}

TEST_F(CollisionInput, UnknownPointInAShape) {
  expect_model_error(kWeight, "{shape: sphere, center: Z, radius: 0.2}", "links[1].shapes[1].center",
                     "no point named 'Z'");
}

TEST_F(CollisionInput, UnknownShapeOrKey) {
  expect_model_error(kWeight, "{shape: cone, center: Q, radius: 0.2}", "links[1].shapes[1].shape",
                     "unknown shape 'cone'");
  expect_model_error(kWeight, "{shape: sphere, center: Q, radius: 0.2, size: 1}", "links[1].shapes[1]", "size");
}

TEST_F(CollisionInput, NonFiniteValue) {
  expect_model_error(kWeight, "{shape: sphere, center: [.nan, 0], radius: 0.2}", "links[1].shapes[1].center", "");
  expect_problem_error(kCrate, "{name: crate, shape: box, center: [-1.2, -1.0], size: [0.2, 0.2], angle: .inf}",
                       "obstacles[0].angle", "");
}

TEST_F(CollisionInput, UnknownNameInAPair) {
  expect_problem_error("clearance: 0.005", "clearance: 0.005\n  check: [[link3, shelf]]", "collisions.check[0]",
                       "unknown link or obstacle 'shelf'", "check:");
  expect_problem_error("clearance: 0.005", "clearance: 0.005\n  ignore: [[link9, crate]]", "collisions.ignore[0]",
                       "unknown link or obstacle 'link9'", "ignore:");
}

TEST_F(CollisionInput, PairOfALinkWithItself) {
  expect_problem_error("clearance: 0.005", "clearance: 0.005\n  check: [[link3, link3]]", "collisions.check[0]",
                       "with itself", "check:");
}

TEST_F(CollisionInput, PairsThatAreNeverChecked) {
  expect_problem_error("clearance: 0.005", "clearance: 0.005\n  check: [[link2, link3]]", "collisions.check[0]",
                       "jointed neighbours", "check:");
}

TEST_F(CollisionInput, ObstacleNamesAreTheirOwn) {
  expect_problem_error(kCrate, "{name: link2, shape: box, center: [-1.2, -1.0], size: [0.2, 0.2]}", "obstacles[0].name",
                       "name of a link");
  expect_problem_error(kCrate, kCrate + "\n  - {name: crate, shape: sphere, center: [2, 2], radius: 0.1}",
                       "obstacles[1].name", "duplicate obstacle name", "center: [2, 2]");
}

TEST_F(CollisionInput, NegativeClearance) {
  expect_problem_error("clearance: 0.005", "clearance: -0.005", "collisions.clearance", "negative");
  expect_problem_error("clearance: 0.005", "clearance: 2", "collisions.clearance", "[0, 1]");
}

// Like opposite determinant signs: said at once, with the pair and the distance.
TEST_F(CollisionInput, StartInCollision) {
  const Model m = testing::shipped_model("five_bar");
  const Vec2 weight = five_bar_points(m, testing::five_bar_start_q())[2];
  expect_problem_error(
      kCrate,
      fmt::format("{{name: crate, shape: box, center: [{}, {}], size: [0.2, 0.2]}}", weight.x(), weight.y() + 0.25),
      "start.q", "in collision: link 'link3' and obstacle 'crate' are 0 m apart", "  q: [1.488");
}

}  // namespace
}  // namespace kinoatlas
