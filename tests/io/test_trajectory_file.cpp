// Trajectory files: the round trip, fields of the wrong kind, samples read
// as the parser reaches them, a poll that ends the read.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <functional>
#include <string>

namespace kinoatlas {
namespace {

TEST(TrajectoryFile, PlanRoundTripKeepsEveryNumberAndTheJunction) {
  Problem p = testing::shipped_problem("four_bar_lift");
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
  EXPECT_EQ(file.stats->goal_tree_extensions, planned.stats.goal_tree_extensions);
  EXPECT_GT(planned.stats.goal_tree_extensions, 0);
  // The keys readers of kinoatlas.trajectory.v1 know.
  const nlohmann::json doc = nlohmann::json::parse(testing::read_text(path));
  for (const char* key : {"format", "success", "model", "coordinates", "actuated", "samples", "junction", "goal_error",
                          "singularity_avoidance", "stats", "planner"})
    EXPECT_TRUE(doc.contains(key)) << key;
}

TEST(TrajectoryFile, FieldsOfTheWrongKindAreInputErrorsNamingThem) {
  const std::string good = plan_json(plan(testing::shipped_problem("pendulum_swing_up")));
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
  const std::string good = plan_json(plan(testing::shipped_problem("pendulum_swing_up")));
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
  const std::string text = plan_json(plan(testing::shipped_problem("pendulum_swing_up")));
  const std::size_t samples = parse_trajectory_file(text, "t.json").trajectory.samples.size();
  int polls = 0;
  parse_trajectory_file(text, "t.json", [&] { ++polls; });
  EXPECT_EQ(polls, static_cast<int>((samples + 999) / 1000));  // every thousand samples, from the first
  struct Stop {};
  EXPECT_THROW(parse_trajectory_file(text, "t.json", [] { throw Stop{}; }), Stop);
}

}  // namespace
}  // namespace kinoatlas
