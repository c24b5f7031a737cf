// The upper half's contracts: the metric and the nearest-neighbour indices
// against brute force, the trajectory file's round trip, cancellation,
// validation of problems built in code, and objects that cannot dangle.
#include "test_support.hpp"
#include "../src/planning/ompl/ambient_propagation.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <regex>
#include <stop_token>
#include <type_traits>

namespace kinoatlas {
namespace {

Problem shipped_problem(const std::string& name) {
  return load_problem(testing::source_path("problems/" + name + ".yaml"));
}

// The metric, written out from its definition (metric.hpp) with no shared code.
double metric_by_hand(const Model& model, const VecX& qa, const VecX& va, const VecX& qb, const VecX& vb) {
  double sum = 0.0;
  for (int i = 0; i < model.nq(); ++i) {
    const Joint& j = model.joints[i];
    double dq = qa[i] - qb[i];
    if (j.type == JointType::revolute) dq = std::remainder(dq, 2.0 * std::numbers::pi);
    const double w = 2.0 * std::numbers::pi / (2.0 * j.velocity_limit);
    sum += dq * dq + std::pow(w * (va[i] - vb[i]), 2);
  }
  return std::sqrt(sum);
}

TEST(Metric, IsTheReferencesWeightedWrappedDistance) {
  const Model model = testing::shipped_model("five_bar");
  const StateManifold manifold(model, {true, 0.054});
  const StateMetric metric(manifold);
  std::mt19937 rng(7);
  for (int k = 0; k < 50; ++k) {
    const VecX qa = testing::random_configuration(model, testing::seed_configuration(model), rng, 2.0);
    const VecX qb = testing::random_configuration(model, testing::seed_configuration(model), rng, 2.0);
    const VecX va = testing::random_tangent_velocity(model, qa, rng, 10.0);
    const VecX vb = testing::random_tangent_velocity(model, qb, rng, 10.0);
    const double expected = metric_by_hand(model, qa, va, qb, vb);
    EXPECT_NEAR(metric.distance(qa, va, qb, vb), expected, 1e-12 * (1.0 + expected));
    VecX diff(2 * model.nq());
    metric.difference(manifold.compose(qa, va, 1.0), manifold.compose(qb, vb, 1.0), diff);
    EXPECT_NEAR(diff.norm(), expected, 1e-12 * (1.0 + expected));
  }
  // A full turn of an angle is no distance at all.
  VecX q = testing::five_bar_start_q(), v = VecX::Zero(5), q_turned = q;
  q_turned[0] += 2.0 * std::numbers::pi;
  EXPECT_NEAR(metric.distance(q, v, q_turned, v), 0.0, 1e-12);
}

// Each layer includes only itself and the layers below it (docs/DESIGN.md:
// core <- model <- collision <- manifold <- trajectory <- planning,
// execution <- io <- benchmark, view), in the public headers and in the
// sources.
TEST(Layers, NoLayerIncludesOneAboveIt) {
  namespace fs = std::filesystem;
  const std::map<std::string, int> rank{{"core", 0},       {"model", 1},    {"collision", 2}, {"manifold", 3},
                                        {"trajectory", 4}, {"planning", 5}, {"execution", 5}, {"io", 6},
                                        {"benchmark", 7},  {"view", 7}};
  // <kinoatlas/X/...>, "X/...", "../X/...": the layer X included.
  const std::regex include(R"(^\s*#\s*include\s*[<"](?:kinoatlas/)?(?:\.\./)*([a-z_]+)/)");
  int files = 0;
  for (const char* root : {"include/kinoatlas", "src"})
    for (const auto& [layer, level] : rank) {
      const fs::path dir = fs::path(testing::source_path(root)) / layer;
      if (!fs::exists(dir)) continue;
      for (const auto& entry : fs::recursive_directory_iterator(dir)) {
        const std::string ext = entry.path().extension().string();
        if (!entry.is_regular_file() || (ext != ".hpp" && ext != ".cpp")) continue;
        ++files;
        std::ifstream in(entry.path());
        std::string line;
        for (int n = 1; std::getline(in, line); ++n) {
          std::smatch m;
          if (!std::regex_search(line, m, include)) continue;
          const auto included = rank.find(m[1].str());
          if (included == rank.end()) continue;
          EXPECT_TRUE(included->second < level || included->first == layer)
              << entry.path().string() << ":" << n << ": " << layer << " includes " << included->first;
        }
      }
    }
  EXPECT_GT(files, 100);  // the folders were found
}

TEST(PointIndex, NearestAndWithinAgreeWithBruteForce) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  const int dim = 4, n = 3000;
  PointIndex index(dim);
  std::vector<VecX> points;
  for (int i = 0; i < n; ++i) {
    points.push_back(VecX::NullaryExpr(dim, [&](Eigen::Index) { return normal(rng); }));
    EXPECT_EQ(index.add(points.back()), i);
  }
  std::vector<int> found;
  for (int k = 0; k < 100; ++k) {
    const VecX query = VecX::NullaryExpr(dim, [&](Eigen::Index) { return normal(rng); });
    std::vector<std::pair<double, int>> by_distance;
    for (int i = 0; i < n; ++i) by_distance.emplace_back((points[i] - query).norm(), i);
    std::sort(by_distance.begin(), by_distance.end());
    index.nearest(query.data(), 5, found);
    ASSERT_EQ(found.size(), 5u);
    for (int j = 0; j < 5; ++j) EXPECT_EQ(found[j], by_distance[j].second);
    const double radius = 0.8;
    index.within(query.data(), radius, found);
    std::sort(found.begin(), found.end());
    std::vector<int> inside;
    for (const auto& [d, i] : by_distance)
      if (d <= radius) inside.push_back(i);
    std::sort(inside.begin(), inside.end());
    EXPECT_EQ(found, inside);
  }
}

// An approximate search finds points within sqrt(1 + eps) of the true k
// nearest's distances (nanoflann's eps is on squared distances), and looks
// at fewer cells for it: far queries, as a planner's targets are.
TEST(PointIndex, ApproximateNearestIsWithinItsBoundOfBruteForce) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  const int dim = 6, n = 20000;
  PointIndex index(dim);
  std::vector<VecX> points;
  for (int i = 0; i < n; ++i) {
    points.push_back(VecX::NullaryExpr(dim, [&](Eigen::Index) { return normal(rng); }));
    index.add(points.back());
  }
  std::vector<int> found;
  int differs = 0;
  for (const double eps : {0.5, 1.0, 3.0}) {
    for (int k = 0; k < 100; ++k) {
      const VecX query = VecX::NullaryExpr(dim, [&](Eigen::Index) { return 4.0 * normal(rng); });
      double nearest = std::numeric_limits<double>::infinity();
      for (const VecX& point : points) nearest = std::min(nearest, (point - query).norm());
      index.nearest(query.data(), 1, found, eps);
      ASSERT_EQ(found.size(), 1u);
      const double d = (points[found[0]] - query).norm();
      EXPECT_LE(d, std::sqrt(1.0 + eps) * nearest * (1.0 + 1e-6)) << eps;
      differs += d > nearest;
    }
  }
  EXPECT_GT(differs, 0) << "never approximate: the bound above would test nothing";
}

// The throw's manifold and metric, for motion trees built by hand.
struct ThrowSpace {
  ThrowSpace() = default;
  ThrowSpace(const ThrowSpace&) = delete;  // the manifold and metric point into it
  const Problem p = shipped_problem("five_bar_throw");
  const StateManifold manifold{p.model, p.avoidance};
  const StateMetric metric{manifold};

  // A state near the start: configuration spread and rate about `speed`.
  VecX random_state(std::mt19937& rng, double spread, double speed) const {
    const VecX q = testing::random_configuration(p.model, p.start_q, rng, spread);
    return manifold.compose(q, testing::random_tangent_velocity(p.model, q, rng, speed), 1.0);
  }
  // `tree` filled with n random states (spread 1.5, 8 rad/s), also into `states`.
  void fill(MotionTree& tree, int n, std::mt19937& rng, std::vector<VecX>& states) const {
    const VecX no_action = VecX::Zero(p.model.na());
    for (int i = 0; i < n; ++i) {
      states.push_back(random_state(rng, 1.5, 8.0));
      tree.add(states.back(), -1, i == 0 ? -1 : 0, no_action, 0.0);
    }
  }
};

TEST(MotionTree, NearestIsTheMetricsNearestNode) {
  const ThrowSpace space;
  const auto& [p, manifold, metric] = space;
  MotionTree tree(metric, +1, manifold.ambient_dim(), p.model.na());
  std::mt19937 rng(11);
  std::vector<VecX> states;
  space.fill(tree, 1500, rng, states);
  int misses = 0;
  for (int k = 0; k < 200; ++k) {
    const VecX target = space.random_state(rng, 1.5, 8.0);
    int best = 0;
    for (int i = 1; i < static_cast<int>(states.size()); ++i)
      if (metric.distance(states[i], target) < metric.distance(states[best], target)) best = i;
    const int found = tree.nearest(target);
    // The k-d tree ranks by the chord embedding, then re-ranks a few
    // candidates exactly: it may miss only by what the embedding distorts.
    if (found != best) {
      ++misses;
      EXPECT_LT(metric.distance(states[found], target), 1.05 * metric.distance(states[best], target));
    }
  }
  EXPECT_LE(misses, 4) << "nearest differs from brute force in " << misses << " of 200 queries";
}

// Past 10,000 nodes the search is approximate: the node found is within
// sqrt 2 of the nearest's distance, up to what the chord embedding distorts.
TEST(MotionTree, NearestInABigTreeIsWithinTheApproximationsBound) {
  const ThrowSpace space;
  const auto& [p, manifold, metric] = space;
  MotionTree tree(metric, +1, manifold.ambient_dim(), p.model.na());
  std::mt19937 rng(13);
  std::vector<VecX> states;
  space.fill(tree, 12000, rng, states);
  for (int k = 0; k < 100; ++k) {
    const VecX target = space.random_state(rng, 3.0, 16.0);
    double best = std::numeric_limits<double>::infinity();
    for (const VecX& s : states) best = std::min(best, metric.distance(s, target));
    EXPECT_LE(metric.distance(states[tree.nearest(target)], target), std::sqrt(2.0) * 1.05 * best) << k;
  }
}

// has_child_near against brute force over all nodes with that parent.
TEST(MotionTree, HasChildNearIsThatOfTheParentsOwnChildren) {
  const ThrowSpace space;
  const auto& [p, manifold, metric] = space;
  MotionTree tree(metric, -1, manifold.ambient_dim(), p.model.na());
  std::mt19937 rng(5);
  std::vector<VecX> states;
  std::vector<int> parents;
  const VecX no_action = VecX::Zero(p.model.na());
  for (int i = 0; i < 400; ++i) {
    const int parent = i == 0 ? -1 : std::uniform_int_distribution<int>(0, std::max(0, i / 8))(rng);
    // Every fifth node repeats an earlier one's state (a copy of a sibling or of a stranger).
    VecX x;
    if (i % 5 == 4) {
      x = states[std::uniform_int_distribution<int>(0, i - 1)(rng)];
    } else {
      x = space.random_state(rng, 0.3, 1.0);
    }
    states.push_back(x);
    parents.push_back(parent);
    ASSERT_EQ(tree.add(x, -1, parent, no_action, 0.0), i);
  }
  int near_found = 0;
  for (int k = 0; k < 2000; ++k) {
    const int node = std::uniform_int_distribution<int>(0, 399)(rng);
    const VecX& x = states[std::uniform_int_distribution<int>(0, 399)(rng)];
    const double distance = k % 2 ? 1e-6 : 0.5;
    bool brute = false;
    for (int c = 0; c < 400; ++c) brute = brute || (parents[c] == node && metric.distance(states[c], x) <= distance);
    EXPECT_EQ(tree.has_child_near(node, x, distance), brute) << "node " << node << ", query " << k;
    near_found += brute;
  }
  EXPECT_GT(near_found, 20);  // the queries also test the true case
}

// has_child_with_action against brute force: actions from a small set of
// saturated corners, so that siblings and strangers share them.
TEST(MotionTree, HasChildWithActionIsThatOfTheParentsOwnChildren) {
  const ThrowSpace space;
  const auto& [p, manifold, metric] = space;
  MotionTree tree(metric, +1, manifold.ambient_dim(), p.model.na());
  std::mt19937 rng(7);
  const VecX x = manifold.compose(p.start_q, p.start_v, 1.0);
  std::vector<VecX> actions;
  std::vector<int> parents;
  const int na = p.model.na();  // a structured binding is not captured (clang 14)
  const auto corner = [&] {
    VecX u(na);
    for (int i = 0; i < u.size(); ++i) u[i] = std::uniform_int_distribution<int>(0, 1)(rng) ? 15.0 : -15.0;
    return u;
  };
  for (int i = 0; i < 300; ++i) {
    const int parent = i == 0 ? -1 : std::uniform_int_distribution<int>(0, std::max(0, i / 6))(rng);
    actions.push_back(corner());
    parents.push_back(parent);
    ASSERT_EQ(tree.add(x, -1, parent, actions.back(), 0.1), i);
  }
  int found = 0;
  for (int k = 0; k < 1000; ++k) {
    const int node = std::uniform_int_distribution<int>(0, 299)(rng);
    VecX u = corner();
    if (k % 3 == 0) u[0] = std::nextafter(u[0], 0.0);  // exactly, not nearly
    bool brute = false;
    for (int c = 0; c < 300; ++c) brute = brute || (parents[c] == node && actions[c] == u);
    EXPECT_EQ(tree.has_child_with_action(node, u), brute) << "node " << node << ", query " << k;
    found += brute;
  }
  EXPECT_GT(found, 50);
}

TEST(TrajectoryFile, PlanRoundTripKeepsEveryNumberAndTheJunction) {
  Problem p = shipped_problem("four_bar_lift");
  p.planner.close_gap = false;
  const PlanResult planned = plan(p);
  ASSERT_TRUE(planned.solved());
  const std::string path = testing::test_dir() + "/round_trip.json";
  write_plan(planned, path);
  const TrajectoryFile file = read_trajectory_file(path);
  EXPECT_TRUE(file.success);
  EXPECT_EQ(testing::trajectory_values(file.trajectory), testing::trajectory_values(planned.trajectory));
  EXPECT_EQ(file.trajectory.coordinates, planned.trajectory.coordinates);
  ASSERT_TRUE(file.trajectory.junction && planned.trajectory.junction);
  EXPECT_EQ(file.trajectory.junction->index, planned.trajectory.junction->index);
  EXPECT_EQ(file.trajectory.junction->gap, planned.trajectory.junction->gap);
  ASSERT_TRUE(file.stats);
  EXPECT_EQ(file.stats->nodes, planned.stats.nodes);
  EXPECT_EQ(file.stats->seed, planned.stats.seed);
  // The keys readers of kinoatlas.trajectory.v1 know.
  const nlohmann::json doc = nlohmann::json::parse(testing::read_text(path));
  for (const char* key : {"format", "success", "model", "coordinates", "actuated", "samples", "junction", "goal_error",
                          "singularity_avoidance", "stats", "planner"})
    EXPECT_TRUE(doc.contains(key)) << key;
}

TEST(TrajectoryFile, FieldsOfTheWrongKindAreInputErrorsNamingThem) {
  const std::string good = plan_json(plan(shipped_problem("pendulum_swing_up")));
  auto rejects = [&](const std::function<void(nlohmann::json&)>& mutate, const std::string& field) {
    nlohmann::json doc = nlohmann::json::parse(good);
    mutate(doc);
    try {
      parse_trajectory_file(doc.dump(), "bad.json");
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_EQ(e.file(), "bad.json");
    }
  };
  rejects([](nlohmann::json& d) { d["junction"]["index"] = "3"; }, "junction.index");
  rejects([](nlohmann::json& d) { d["junction"].erase("gap"); }, "junction.gap");
  rejects([](nlohmann::json& d) { d["junction"]["index"] = 100000; }, "junction.index");
  rejects([](nlohmann::json& d) { d["stats"]["nodes"] = "many"; }, "stats.nodes");
  rejects([](nlohmann::json& d) { d["samples"][1]["q"] = 7; }, "samples[1].q");
  rejects([](nlohmann::json& d) { d["format"] = 1; }, "format");
  EXPECT_THROW(parse_trajectory_file("{\"format\": \"kinoatlas.trajectory.v1\", \"t\": 1e400}", "x.json"), InputError);
}

TEST(TrajectoryFile, SamplesAreReadAsTheParserReachesThemInAnyKeyOrder) {
  const std::string good = plan_json(plan(shipped_problem("pendulum_swing_up")));
  const TrajectoryFile expected = parse_trajectory_file(good, "good.json");
  // The samples ahead of the names that give their lengths, and "samples"
  // keys below the top level (kept in the document, not streamed).
  nlohmann::json doc = nlohmann::json::parse(good);
  const nlohmann::json samples = doc["samples"];
  doc.erase("samples");
  doc["stats"]["samples"] = nlohmann::json::array({1, 2});
  const std::string body = doc.dump();
  const std::string first =
      "{\"samples\": " + samples.dump() + ", \"extra\": {\"samples\": [[1], {}]}, " + body.substr(1);
  const TrajectoryFile read = parse_trajectory_file(first, "first.json");
  EXPECT_EQ(testing::trajectory_values(read.trajectory), testing::trajectory_values(expected.trajectory));
  ASSERT_TRUE(read.trajectory.junction && expected.trajectory.junction);
  EXPECT_EQ(read.trajectory.junction->index, expected.trajectory.junction->index);

  auto field_of = [](const std::string& text) {
    try {
      parse_trajectory_file(text, "bad.json");
    } catch (const InputError& e) {
      return e.field();
    }
    return std::string("(accepted)");
  };
  nlohmann::json bad = samples;
  bad[2]["u"].push_back(0.0);  // one action too many, seen once the names are read
  EXPECT_EQ(field_of("{\"samples\": " + bad.dump() + ", " + body.substr(1)), "samples[2].u");
  bad = samples;
  bad[1] = 3;
  EXPECT_EQ(field_of("{\"samples\": " + bad.dump() + ", " + body.substr(1)), "samples[1]");
  const std::string twice = "{\"t\": 0, \"t\": 1, \"q\": [0], \"v\": [0], \"u\": [0]}";
  EXPECT_EQ(field_of("{\"samples\": [" + twice + "], " + body.substr(1)), "t");  // duplicate key
  EXPECT_EQ(field_of("{\"samples\": [], \"samples\": [], " + body.substr(1)), "samples");
  EXPECT_EQ(field_of("{\"samples\": 7, " + body.substr(1)), "samples");
  EXPECT_EQ(field_of("{\"samples\": [[[{\"t\": 1e400}]]], " + body.substr(1)), "(syntax)");
}

TEST(TrajectoryFile, APollThatThrowsEndsTheRead) {
  const std::string text = plan_json(plan(shipped_problem("pendulum_swing_up")));
  const std::size_t samples = parse_trajectory_file(text, "t.json").trajectory.samples.size();
  int polls = 0;
  parse_trajectory_file(text, "t.json", [&] { ++polls; });
  EXPECT_EQ(polls, static_cast<int>((samples + 999) / 1000));  // every thousand samples, from the first
  struct Stop {};
  EXPECT_THROW(parse_trajectory_file(text, "t.json", [] { throw Stop{}; }), Stop);
}

TEST(PlanControl, AProgressCallbackOrAStopTokenCancelsThePlan) {
  Problem p = shipped_problem("five_bar_throw");
  p.goal_tolerance = 1e-9;         // never reached
  for (int threads : {1, 2, 3}) {  // one search; its trees on two threads; two searches
    p.planner.threads = threads;
    PlanControl control;
    control.progress_interval = 0.05;
    int reports = 0;
    control.progress = [&](const PlannerStats&) { return ++reports < 3; };
    const PlanResult by_callback = plan(p, control);
    EXPECT_EQ(by_callback.status, PlanStatus::cancelled) << threads;
    EXPECT_EQ(reports, 3) << threads;

    std::stop_source source;
    source.request_stop();
    PlanControl stopped;
    stopped.stop = source.get_token();
    const PlanResult by_token = plan(p, stopped);
    EXPECT_EQ(by_token.status, PlanStatus::cancelled) << threads;
    EXPECT_LE(by_token.stats.iterations, 1) << threads;
  }
}

TEST(Problems, BuiltInCodeAreValidatedLikeFiles) {
  const Problem good = shipped_problem("four_bar_lift");
  EXPECT_NO_THROW(validate_problem(good));
  auto rejects = [&](const std::function<void(Problem&)>& mutate, const std::string& field) {
    Problem p = good;
    mutate(p);
    try {
      validate_problem(p);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
    EXPECT_THROW(plan(p), InputError) << field;
  };
  rejects([](Problem& p) { p.planner.integration.step = 1e-9; }, "planner.step");
  rejects([](Problem& p) { p.planner.action_time = 1e308; }, "planner.action_time");
  rejects([](Problem& p) { p.planner.actions_per_extension = 1000000000; }, "planner.actions_per_extension");
  rejects([](Problem& p) { p.planner.simulated_actions = 65; }, "planner.simulated_actions");
  rejects([](Problem& p) { p.goal_tolerance = std::nan(""); }, "goal_tolerance");
  rejects([](Problem& p) { p.avoidance.margin = 1e-16; }, "singularity_avoidance.margin");
  rejects([](Problem& p) { p.start_q[1] += 0.1; }, "start.q");
  rejects([](Problem& p) { p.goal_v = VecX::Constant(p.goal_v.size(), 1e3); }, "goal.v");
}

TEST(Problems, ParsedFromTextAsFromAFile) {
  const std::string path = testing::source_path("problems/four_bar_lift.yaml");
  const Problem from_file = load_problem(path);
  const Problem from_text = parse_problem(testing::read_text(path), "lift.yaml", testing::source_path("problems"));
  EXPECT_EQ(from_text.source, "lift.yaml");
  EXPECT_EQ(from_text.start_q, from_file.start_q);
  EXPECT_EQ(from_text.goal_v, from_file.goal_v);
  EXPECT_EQ(from_text.planner.seed, from_file.planner.seed);
  std::string text = testing::read_text(path);
  const std::size_t at = text.find("planner:\n");
  ASSERT_NE(at, std::string::npos);
  text.insert(at + 9, "  step: 1e-9\n");  // below its documented range
  const int line = static_cast<int>(std::count(text.begin(), text.begin() + at, '\n')) + 2;
  try {
    parse_problem(text, "text.yaml", testing::source_path("problems"));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "text.yaml");
    EXPECT_EQ(e.line(), line);
    EXPECT_EQ(e.field(), "planner.step");
  }
}

TEST(OutputFile, WritesWholeFollowsLinksAndLeavesDevicesAndNothingBehind) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(testing::test_dir()) / "output_file_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string file = (dir / "plan.json").string();
  write_file_atomically(file, "first");
  write_file_atomically(file, "second, longer");
  EXPECT_EQ(testing::read_text(file), "second, longer");
  // A link keeps being a link; the file it names gets the text.
  fs::create_symlink("target.json", dir / "link.json");
  write_file_atomically((dir / "link.json").string(), "through the link");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir / "link.json")));
  EXPECT_EQ(testing::read_text((dir / "target.json").string()), "through the link");
  // A device is written to, never replaced by a file.
  write_file_atomically("/dev/null", "discarded");
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  // Failures name the path; no temporary file is left beside the target.
  try {
    write_file_atomically((dir / "missing" / "x.json").string(), "never");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "missing" / "x.json").string());
  }
  EXPECT_THROW(write_file_atomically(dir.string(), "a directory"), InputError);
  EXPECT_THROW(write_file_atomically("", "no name"), InputError);
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(dir)) entries += entry.path().filename().string()[0] == '.';
  EXPECT_EQ(entries, 0) << "temporary files left in " << dir;
}

// Objects that keep a pointer to what they were built from cannot be built
// from a temporary.
static_assert(!std::is_constructible_v<StateManifold, Model&&, SingularityAvoidance>);
static_assert(!std::is_constructible_v<StateMetric, StateManifold&&>);
static_assert(!std::is_constructible_v<Atlas, StateManifold&&, AtlasSettings>);
static_assert(!std::is_constructible_v<LocalIntegrator, Atlas&&, IntegratorSettings>);
static_assert(!std::is_constructible_v<MotionTree, StateMetric&&, int, int, int>);
static_assert(!std::is_constructible_v<ActuatorStateEstimator, Model&&>);
static_assert(!std::is_constructible_v<ComputedTorque, Model&&, double, double>);
static_assert(std::is_constructible_v<StateManifold, const Model&, SingularityAvoidance>);

TEST(PlannerKinds, EveryNameParsesBackToItsKind) {
  const std::string names = planner_kind_names();
  int count = 0;
  for (std::size_t at = 0; at < names.size();) {
    const std::size_t end = std::min(names.find(", ", at), names.size());
    PlannerKind kind;
    ASSERT_TRUE(parse_planner_kind(names.substr(at, end - at), kind)) << names;
    EXPECT_EQ(to_string(kind), names.substr(at, end - at));
    EXPECT_EQ(ambient_propagation(kind), names.substr(at, end - at).ends_with("-ambient"));
    ++count;
    at = end + 2;
  }
  EXPECT_EQ(count, 7);
  PlannerKind kind;
  EXPECT_FALSE(parse_planner_kind("ompl-kpiece-", kind));
}

// The baseline's propagator is fixed-step projected RK4: its states are
// ProjectedRk4's, step for step.
TEST(AmbientPropagation, IsProjectedRk4InEqualSteps) {
  const Problem p = shipped_problem("five_bar_throw");
  const StateManifold manifold(p.model, p.avoidance);
  DynamicsData dynamics(p.model);
  const VecX x0 = manifold.state_of(p.start_q, p.start_v, dynamics);
  detail::AmbientPropagation propagation(manifold, nullptr, manifold.b(x0) < 0 ? -1.0 : 1.0);
  const VecX u = VecX::Constant(p.model.na(), 3.0);
  VecX x = x0;
  std::vector<double> times;
  std::vector<VecX> states;
  ASSERT_TRUE(propagation.propagate(x, u, 0.0101, [&](double t, const VecX& s) {
    times.push_back(t);
    states.push_back(s);
  }));
  ASSERT_EQ(times.size(), 5u);  // ceil(0.0101 / 2.5e-3) equal steps
  ProjectedRk4 rk4(p.model);
  VecX q = p.start_q, v = p.start_v;
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_NEAR(times[k], 0.0101 * static_cast<double>(k + 1) / 5.0, 1e-15);
    rk4.step(p.model, q, v, u, 0.0101 / 5.0);
    EXPECT_LT((states[k] - manifold.state_of(q, v, dynamics)).norm(), 1e-13) << k;
  }
  EXPECT_EQ(x, states.back());
}

// With the margin just inside the start's |det(Phi_r)|, a push that lowers
// it is refused at the first step that would enter the margin, and the
// state stays at the last one outside it.
TEST(AmbientPropagation, RefusesTheFirstStepIntoTheMargin) {
  const Problem p = shipped_problem("five_bar_throw");
  DynamicsData dynamics(p.model);
  const double det0 = 1.0 / StateManifold(p.model, p.avoidance).b_of(p.start_q, dynamics);
  const StateManifold manifold(p.model, {true, 0.999 * std::abs(det0)});
  const VecX x0 = manifold.state_of(p.start_q, p.start_v, dynamics);
  int refused = 0;
  for (double sign : {1.0, -1.0}) {
    detail::AmbientPropagation propagation(manifold, nullptr, det0 < 0 ? -1.0 : 1.0);
    const VecX u = sign * effort_limits(p.model);
    VecX x = x0;
    int steps = 0;
    if (propagation.propagate(x, u, 0.2, [&](double, const VecX&) { ++steps; })) continue;
    ++refused;
    EXPECT_TRUE(propagation.valid(x));
    EXPECT_LE(std::abs(manifold.b(x)) * manifold.avoidance().margin, 1.0);
    ProjectedRk4 rk4(p.model);  // the refused step, by hand
    VecX q = manifold.q(x), v = manifold.v(x);
    rk4.step(p.model, q, v, u, detail::kAmbientStep);
    EXPECT_GT(std::abs(manifold.b_of(q, dynamics)) * manifold.avoidance().margin, 1.0) << steps;
  }
  EXPECT_GE(refused, 1);
}

#ifdef KINOATLAS_TEST_OMPL
// An OMPL kind's plan of the pendulum swing-up, with what every kind must
// give: solved, by that kind, within the goal tolerance, accepted by check.
PlanResult checked_pendulum_plan(PlannerKind kind, const Problem& p) {
  PlanResult result = plan_with(p, kind);
  EXPECT_TRUE(result.solved()) << result.message;
  EXPECT_EQ(result.planner, kind);
  EXPECT_TRUE(result.goal_error && *result.goal_error <= p.goal_tolerance);
  EXPECT_GT(result.stats.nodes, 1);
  const CheckReport report = check_trajectory(p, result.trajectory);
  EXPECT_TRUE(report.passed()) << format_report(report, p);
  return result;
}

Problem pendulum_for_ompl() {
  Problem p = shipped_problem("pendulum_swing_up");
  p.planner.time_limit = 20.0;
  return p;
}

// The baseline's samples are its propagator's: each is one projected RK4
// step from the one before.
TEST(OmplAdapter, AmbientKpiecePlansWhatCheckAcceptsInFixedSteps) {
  const Problem p = pendulum_for_ompl();
  const PlanResult result = checked_pendulum_plan(PlannerKind::ompl_kpiece_ambient, p);
  EXPECT_EQ(result.stats.charts, 0);
  ProjectedRk4 rk4(p.model);
  const auto& samples = result.trajectory.samples;
  ASSERT_GT(samples.size(), 10u);
  double worst = 0.0;
  for (std::size_t k = 0; k + 1 < samples.size(); ++k) {
    const double h = samples[k + 1].t - samples[k].t;
    EXPECT_NEAR(h, detail::kAmbientStep, 1e-12) << k;
    VecX q = samples[k].q, v = samples[k].v;
    rk4.step(p.model, q, v, samples[k].u, h);
    worst = std::max({worst, (q - samples[k + 1].q).norm(), (v - samples[k + 1].v).norm()});
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(OmplAdapter, KpieceThroughTheLibraryPlansWhatCheckAccepts) {
  const PlanResult result = checked_pendulum_plan(PlannerKind::ompl_kpiece, pendulum_for_ompl());
  EXPECT_FALSE(result.trajectory.junction);  // one tree
}

// The progress callback is called while OMPL plans, and false from it
// cancels the plan at once (Python's Ctrl-C arrives so).
TEST(OmplAdapter, AProgressCallbackThatSaysStopCancelsThePlan) {
  Problem p = pendulum_for_ompl();
  p.goal_tolerance = 1e-9;  // never reached: only the callback ends the plan
  p.planner.time_limit = 60.0;
  PlanControl control;
  control.progress_interval = 0.05;
  int calls = 0;
  double last_time = -1.0;
  control.progress = [&](const PlannerStats& s) {
    EXPECT_GT(s.planning_time_s, last_time);
    EXPECT_GT(s.nodes, 0);
    EXPECT_GT(s.best_gap, p.goal_tolerance);
    last_time = s.planning_time_s;
    return ++calls < 3;
  };
  const PlanResult result = plan_with(p, PlannerKind::ompl_kpiece_ambient, control);
  EXPECT_EQ(result.status, PlanStatus::cancelled) << result.message;
  EXPECT_EQ(calls, 3);
  EXPECT_LT(result.stats.planning_time_s, 30.0);  // not the time limit (a bound for slow builds, not a timing)
}

TEST(OmplAdapter, RunsOnOneThreadOnly) {
  Problem p = pendulum_for_ompl();
  p.planner.threads = 2;
  try {
    plan_with(p, PlannerKind::ompl_kpiece);
    ADD_FAILURE() << "planned on two threads";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "planner.threads");
  }
}
#else
TEST(OmplAdapter, IsAnInputErrorWhenNotBuiltIn) {
  EXPECT_FALSE(planner_available(PlannerKind::ompl_kpiece));
  EXPECT_THROW(plan_with(shipped_problem("pendulum_swing_up"), PlannerKind::ompl_kpiece), InputError);
}
#endif

}  // namespace
}  // namespace kinoatlas
