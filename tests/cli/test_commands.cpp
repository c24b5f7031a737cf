// plan, check and bench as a user runs them: exit codes and output files.
#include "test_support.hpp"

#include <kinoatlas/core/version.hpp>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace kinoatlas {
namespace {

// A written file as the JSON a reader of the format sees.
nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(testing::read_text(path)); }

std::string problem_path(const std::string& name) { return testing::source_path("problems/" + name + ".yaml"); }

TEST(PlanCommand, SolvesAndWritesTheAnnotatedTrajectory) {
  const std::string out = testing::test_dir() + "/swing_up.json";
  std::string err;
  ASSERT_EQ(testing::run_cli("plan " + problem_path("pendulum_swing_up") + " --seed 3 --out " + out, &err), 0) << err;
  EXPECT_NE(err.find("solved in"), std::string::npos) << err;
  const nlohmann::json t = read_json(out);
  EXPECT_TRUE(t["success"].get<bool>());
  EXPECT_TRUE(t["singularity_avoidance"].get<bool>());
  EXPECT_TRUE(t["junction"].is_object());
  EXPECT_EQ(t["stats"]["seed"], 3);
  for (const char* key : {"planning_time_s", "cpu_time_s", "nodes", "charts", "iterations"})
    EXPECT_TRUE(t["stats"].contains(key)) << key;
  EXPECT_TRUE(t.contains("goal_error"));
  ASSERT_TRUE(t["samples"][0].contains("b"));

  EXPECT_EQ(testing::run_cli("check " + problem_path("pendulum_swing_up") + " " + out, &err), 0) << err;
}

TEST(PlanCommand, ExitsOneAtTheLimitWithStatistics) {
  // The throw with a goal tolerance the trees never meet within: the search
  // runs to its limit however fast the machine (the throw itself is solved
  // in under a second).
  const std::string problem = testing::test_dir() + "/throw_unreachable.yaml";
  std::string text = testing::read_text(problem_path("five_bar_throw"));
  const auto replace = [&](const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  };
  replace("model: ../models/", "model: " + testing::source_path("models") + "/");
  replace("goal_tolerance: 0.31622776601683794", "goal_tolerance: 1e-6");
  std::ofstream(problem) << text;
  const std::string out = testing::test_dir() + "/throw_limit.json";
  std::string err;
  EXPECT_EQ(testing::run_cli("plan " + problem + " --time-limit 0.3 --out " + out, &err), 1);
  EXPECT_NE(err.find("no plan within the limits"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << "one line when not a terminal: " << err;
  const nlohmann::json t = read_json(out);
  EXPECT_FALSE(t["success"].get<bool>());
  EXPECT_GT(t["stats"]["nodes"].get<int>(), 2);
}

TEST(PlanCommand, RejectsANegativeSeedOrTimeLimit) {
  std::string err;
  EXPECT_EQ(testing::run_cli("plan " + problem_path("pendulum_swing_up") + " --seed -3", &err), 2);
  EXPECT_NE(err.find("--seed"), std::string::npos) << err;
  EXPECT_EQ(testing::run_cli("plan " + problem_path("pendulum_swing_up") + " --time-limit -5", &err), 2);
  EXPECT_NE(err.find("--time-limit: -5 is outside (0, 1000000]"), std::string::npos) << err;
}

TEST(CheckCommand, FailsOnATamperedPlan) {
  const std::string out = testing::test_dir() + "/swing_up_tampered.json";
  std::string err;
  ASSERT_EQ(testing::run_cli("plan " + problem_path("pendulum_swing_up") + " --out " + out, &err), 0) << err;
  nlohmann::json doc;
  std::ifstream(out) >> doc;
  doc["samples"][5]["u"][0] = -doc["samples"][5]["u"][0].get<double>();
  std::ofstream(out) << doc.dump();
  EXPECT_EQ(testing::run_cli("check " + problem_path("pendulum_swing_up") + " " + out, &err), 1);
}

#ifdef KINOATLAS_TEST_OMPL
TEST(BenchCommand, PrintsOneTableOverSeeds) {
  const std::string json = testing::test_dir() + "/bench.json";
  const std::string table = testing::test_dir() + "/bench.md";
  std::string err;
  ASSERT_EQ(testing::run_cli("bench " + problem_path("pendulum_swing_up") + " --seeds 1-3 --jobs 2 --out " + json +
                                 " --planners atlas-rrt,ompl-kpiece > " + table,
                             &err),
            0)
      << err;
  const std::string text = testing::read_text(table);
  EXPECT_NE(text.find("solved 3/3 (check passed 3"), std::string::npos) << text;
  EXPECT_NE(text.find("### Planners side by side"), std::string::npos) << text;
  EXPECT_NE(text.find("| ompl-kpiece | 3/3 | 3 |"), std::string::npos) << text;
  nlohmann::json doc;
  std::ifstream(json) >> doc;
  EXPECT_EQ(doc["format"], "kinoatlas.bench.v1");
  EXPECT_EQ(doc["experiments"][0]["planners"][0]["planner"], "atlas-rrt");
  EXPECT_EQ(doc["experiments"][0]["planners"][0]["runs"].size(), 3u);
  EXPECT_EQ(doc["experiments"][0]["planners"][1]["planner"], "ompl-kpiece");
  EXPECT_EQ(doc["experiments"][0]["planners"][1]["runs"].size(), 3u);
}

TEST(BenchCommand, ThreadsAreForAtlasRrtOnly) {
  std::string err;
  EXPECT_EQ(testing::run_cli("bench " + problem_path("pendulum_swing_up") +
                                 " --seeds 1 --planners atlas-rrt,ompl-kpiece --threads 2",
                             &err),
            2);
  EXPECT_NE(err.find("--threads"), std::string::npos) << err;
}
#endif

// A record names the command that made it; that command makes the same
// runs again, and `bench summary` tables the record.
TEST(BenchCommand, TheRecordsCommandMakesItAgainAndTheSummaryTablesIt) {
  const std::string dir = testing::test_dir();
  const std::string problem = problem_path("pendulum_swing_up");
  std::string err;
  ASSERT_EQ(testing::run_cli("bench " + problem + " --seeds 1-2 --jobs 1 --effort-limit 2 --out " + dir + "/a.json > " +
                                 dir + "/a.md",
                             &err),
            0)
      << err;
  const BenchmarkRecord a = read_benchmark_file(dir + "/a.json");
  EXPECT_EQ(a.command, "kinoatlas bench " + problem + " --seeds 1-2 --planners atlas-rrt --jobs 1 --effort-limit 2");
  // The program's build: this library's version, a commit, the compiler.
  EXPECT_EQ(a.build.rfind("kinoatlas " + std::string(library_version()) + " (", 0), 0u) << a.build;
  EXPECT_NE(a.build.find("), "), std::string::npos) << a.build;
  ASSERT_EQ(
      testing::run_cli(
          a.command.substr(std::string("kinoatlas ").size()) + " --out " + dir + "/b.json > " + dir + "/b.md", &err),
      0)
      << err;
  const BenchmarkRecord b = read_benchmark_file(dir + "/b.json");
  ASSERT_EQ(b.command, a.command);
  for (std::size_t i = 0; i < 2; ++i) {
    const BenchmarkRun &ra = a.experiments[0].planners[0].second[i], &rb = b.experiments[0].planners[0].second[i];
    EXPECT_TRUE(ra.solved) << i;
    EXPECT_EQ(ra.stats.nodes, rb.stats.nodes) << i;
    EXPECT_EQ(ra.duration, rb.duration) << i;
  }
  ASSERT_EQ(testing::run_cli("bench summary " + dir + "/a.json " + dir + "/b.json --out " + dir + "/s.md", &err), 0)
      << err;
  const std::string summary = testing::read_text(dir + "/s.md");
  EXPECT_NE(summary.find("| pendulum_swing_up | 2 | 1-2 | "), std::string::npos) << summary;
  EXPECT_NE(summary.find(" | 2/2 | 2 | 2 | "), std::string::npos) << summary;
  EXPECT_NE(summary.find(a.command + "\n" + a.command + "\n```"), std::string::npos) << summary;
  EXPECT_EQ(testing::run_cli("bench summary " + dir + "/a.md", &err), 2);
  EXPECT_NE(err.find("a.md"), std::string::npos) << err;
  EXPECT_EQ(testing::run_cli("bench summary " + dir + "/a.json --out " + dir + "/a.json", &err), 2);
  EXPECT_NE(err.find("--out"), std::string::npos) << err;
}

TEST(PlanCommand, ThreadsSayHowTheyAreSpentAndWhichSearchWon) {
  const std::string out = testing::test_dir() + "/swing_up_threads.json";
  std::string err;
  ASSERT_EQ(testing::run_cli("plan " + problem_path("pendulum_swing_up") + " --seed 2 --threads 4 --out " + out, &err),
            0)
      << err;
  EXPECT_NE(err.find("seed 2; 4 threads, 2 searches, the winner's seed " + std::to_string(search_seed(2, 1))),
            std::string::npos)
      << err;  // search 1 meets first for seed 2
  nlohmann::json doc;
  std::ifstream(out) >> doc;
  EXPECT_EQ(doc["stats"]["threads"], 4);
  EXPECT_EQ(doc["stats"]["search_seed"], search_seed(2, 1));
  ASSERT_EQ(testing::run_cli("plan " + problem_path("pendulum_swing_up") + " --seed 2 --threads 2 --out " + out, &err),
            0)
      << err;
  EXPECT_NE(err.find("seed 2; 2 threads, a tree on each"), std::string::npos) << err;
  EXPECT_EQ(testing::run_cli("plan " + problem_path("pendulum_swing_up") + " --threads 0 --out " + out, &err), 2);
  EXPECT_NE(err.find("--threads"), std::string::npos) << err;
  const std::string table = testing::test_dir() + "/bench_threads.md";
  ASSERT_EQ(testing::run_cli(
                "bench " + problem_path("pendulum_swing_up") + " --seeds 1 --jobs 1 --threads 2 > " + table, &err),
            0)
      << err;
  EXPECT_NE(testing::read_text(table).find("1 job(s), 2 threads per run"), std::string::npos);
}

TEST(BenchCommand, WritesOmplsLogAndDatabaseAndMergesShards) {
  const std::string dir = testing::test_dir() + "/bench_files";
  std::filesystem::remove_all(dir);
  for (const char* d : {"", "/s1", "/s2"}) std::filesystem::create_directories(dir + d);
  const std::string bench = "bench " + problem_path("pendulum_swing_up") + " --seeds 1-3 --jobs 1 --max-nodes 3000";
  std::string err;
  ASSERT_EQ(
      testing::run_cli(bench + " --db " + dir + "/runs.db --ompl-log " + dir + "/runs.log > " + dir + "/t.md", &err), 0)
      << err;
  EXPECT_TRUE(testing::read_text(dir + "/runs.log").starts_with("kinoatlas version "));
  EXPECT_TRUE(testing::read_text(dir + "/runs.db").starts_with(std::string("SQLite format 3\0", 16)));
  for (const char* shard : {"1/2", "2/2"})
    ASSERT_EQ(testing::run_cli(bench + " --shard " + shard + " --save " + dir + "/s" + shard[0] + " > " + dir + "/t.md",
                               &err),
              0)
        << err;
  EXPECT_TRUE(std::filesystem::exists(dir + "/s1/bench_shard-1-of-2.json"));
  ASSERT_EQ(testing::run_cli("bench merge " + dir + "/s1 " + dir + "/s2 --out " + dir + "/merged.md", &err), 0) << err;
  EXPECT_NE(testing::read_text(dir + "/merged.md").find("| 3 |"), std::string::npos);
  // A shard missing, a shard given twice, a directory without a record, a bad shard.
  EXPECT_EQ(testing::run_cli("bench merge " + dir + "/s1 --out " + dir + "/m.md", &err), 2);
  EXPECT_NE(err.find("shard 2/2 is missing"), std::string::npos) << err;
  EXPECT_EQ(testing::run_cli("bench merge " + dir + "/s1 " + dir + "/s1 " + dir + "/s2", &err), 2);
  EXPECT_NE(err.find("is also"), std::string::npos) << err;
  EXPECT_EQ(testing::run_cli("bench merge " + dir, &err), 2);
  EXPECT_NE(err.find("no bench*.json record"), std::string::npos) << err;
  EXPECT_EQ(testing::run_cli(bench + " --shard 3/2", &err), 2);
  EXPECT_NE(err.find("--shard: '3/2' is not a shard"), std::string::npos) << err;
  EXPECT_EQ(testing::run_cli("bench --seeds 1-2", &err), 2);
  EXPECT_NE(err.find("needs a problem file"), std::string::npos) << err;
  // Outputs are never an input: the merge's database over a shard's record.
  EXPECT_EQ(
      testing::run_cli("bench merge " + dir + "/s1 " + dir + "/s2 --db " + dir + "/s1/bench_shard-1-of-2.json", &err),
      2);
  EXPECT_NE(err.find("--db"), std::string::npos) << err;
  // Nor a file that is not a kinoatlas database: refused before any work, kept.
  std::ofstream(dir + "/notes.db") << "my notes\n";
  EXPECT_EQ(testing::run_cli("bench merge " + dir + "/s1 " + dir + "/s2 --db " + dir + "/notes.db", &err), 2);
  EXPECT_NE(err.find("notes.db: exists and is not a kinoatlas benchmark database"), std::string::npos) << err;
  EXPECT_EQ(testing::read_text(dir + "/notes.db"), "my notes\n");
  EXPECT_EQ(testing::run_cli(bench + " " + problem_path("pendulum_swing_up") + " --out " + dir + "/x.json", &err), 2);
  EXPECT_NE(err.find("have the same name"), std::string::npos) << err;
}

TEST(BenchCommand, ShowsProgressOnATerminalOnly) {
  const std::string dir = testing::test_dir();
  const std::string bench = std::string(KINOATLAS_CLI) + " bench " + problem_path("pendulum_swing_up") +
                            " --seeds 1-3 --jobs 1 --max-nodes 3000";
  std::string err;
  ASSERT_EQ(testing::run_cli("bench " + problem_path("pendulum_swing_up") +
                                 " --seeds 1-3 --jobs 1 --max-nodes 3000 > " + dir + "/quiet.md",
                             &err),
            0);
  EXPECT_EQ(err, "");  // into a file: the tables, nothing else
  // util-linux's script(1) gives the program a terminal.
  ASSERT_EQ(std::system(("script -qec '" + bench + " > /dev/null' " + dir + "/terminal.txt > /dev/null").c_str()), 0);
  const std::string shown = testing::read_text(dir + "/terminal.txt");
  EXPECT_NE(shown.find("atlas-rrt seed 2: solved in"), std::string::npos) << shown;
  EXPECT_NE(shown.find("[3/3 runs, 3 solved, "), std::string::npos) << shown;
  EXPECT_NE(shown.find("s left]"), std::string::npos) << shown;
}

TEST(BenchCommand, HarderTasksAndGrowthFromTheCommandLine) {
  const std::string table = testing::test_dir() + "/bench_growth.md";
  std::string err;
  ASSERT_EQ(testing::run_cli("bench " + problem_path("pendulum_swing_up") +
                                 " --seeds 1-2 --jobs 1 --goal-tolerance 1e-300 --max-nodes 2100 --growth > " + table,
                             &err),
            0)
      << err;
  const std::string text = testing::read_text(table);
  EXPECT_NE(text.find("solved 0/2"), std::string::npos) << text;
  EXPECT_NE(text.find("#### How the cost grows"), std::string::npos) << text;
  EXPECT_NE(text.find("| 1000 | 2 |"), std::string::npos) << text;
  EXPECT_NE(text.find("| 2000 | 2 |"), std::string::npos) << text;
  for (const char* bad : {"--effort-limit 0", "--goal-tolerance -1", "--margin nan", "--max-nodes 1"}) {
    EXPECT_EQ(testing::run_cli("bench " + problem_path("pendulum_swing_up") + " " + bad, &err), 2) << bad;
    EXPECT_NE(err.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos) << err;
  }
  // Beyond the field's documented range: refused, naming the option, before any worker thread starts.
  EXPECT_EQ(testing::run_cli(
                "bench " + problem_path("pendulum_swing_up") + " --seeds 1-2 --jobs 2 --goal-tolerance 5000", &err),
            2);
  EXPECT_NE(err.find("--goal-tolerance: 5000 is outside (0, 1000]"), std::string::npos) << err;
}

#ifndef KINOATLAS_TEST_OMPL
TEST(PlanCommand, SaysWhenOmplIsNotBuiltIn) {
  std::string err;
  EXPECT_EQ(testing::run_cli("plan " + problem_path("pendulum_swing_up") + " --planner ompl-kpiece", &err), 2);
  EXPECT_NE(err.find("--planner: ompl-kpiece is not built in"), std::string::npos) << err;
}
#else
TEST(PlanCommand, OmplPlannersSolveTheSwingUpOnOurManifold) {
  const std::string out = testing::test_dir() + "/swing_up_ompl.json";
  std::string err;
  for (const char* planner : {"ompl-kpiece", "ompl-sst", "ompl-rrt"}) {
    ASSERT_EQ(testing::run_cli("plan " + problem_path("pendulum_swing_up") + " --planner " + planner +
                                   " --time-limit 20 --out " + out,
                               &err),
              0)
        << planner << ": " << err;
    const nlohmann::json t = read_json(out);
    EXPECT_EQ(t["planner"], planner);
    EXPECT_EQ(testing::run_cli("check " + problem_path("pendulum_swing_up") + " " + out, &err), 0)
        << planner << ": " << err;
  }
  EXPECT_EQ(testing::run_cli("plan " + problem_path("pendulum_swing_up") + " --planner prm --out " + out, &err), 2);
  EXPECT_NE(err.find("unknown planner 'prm'"), std::string::npos) << err;
}
#endif

TEST(BenchCommand, RejectsBadSeeds) {
  std::string err;
  EXPECT_EQ(testing::run_cli("bench " + problem_path("pendulum_swing_up") + " --seeds 5-2", &err), 2);
  EXPECT_NE(err.find("--seeds"), std::string::npos) << err;
}

TEST(RenderCommand, WritesPageStripAndPlotsAndRejectsBadOutputs) {
  const std::string dir = testing::test_dir();
  const std::string motion = dir + "/render_motion.json";
  const std::string lift = problem_path("four_bar_lift");
  std::string err;
  ASSERT_EQ(testing::run_cli("plan " + lift + " --seed 2 --quiet --out " + motion, &err), 0) << err;
  ASSERT_EQ(testing::run_cli(
                "render " + lift + " " + motion + " --out " + dir + "/lift.html --samples 5000 --plot energy", &err),
            0)
      << err;
  EXPECT_NE(testing::read_text(dir + "/lift.html").find("kinoatlas check"), std::string::npos);
  EXPECT_NE(testing::read_text(dir + "/energy.svg").find("kinetic"), std::string::npos);
  ASSERT_EQ(
      testing::run_cli("render " + lift + " " + motion + " --out " + dir + "/lift.svg --frames 3 --samples 5000", &err),
      0)
      << err;

  EXPECT_EQ(testing::run_cli("render " + lift + " " + motion + " --out " + dir + "/lift.png", &err), 2);
  EXPECT_NE(err.find("--out"), std::string::npos) << err;
  EXPECT_EQ(
      testing::run_cli("render " + lift + " " + motion + " --out " + dir + "/x.svg --samples 5000 --plot power", &err),
      2);
  EXPECT_NE(err.find("unknown plot 'power'"), std::string::npos) << err;
  EXPECT_EQ(
      testing::run_cli("render " + problem_path("five_bar_throw") + " " + motion + " --out " + dir + "/x.html", &err),
      2);
  EXPECT_NE(err.find("trajectory is for 'four_bar'"), std::string::npos) << err;
  // Another plan beside this one: its curves dashed, in the page and the plots.
  const std::string other = dir + "/render_other.json";
  ASSERT_EQ(testing::run_cli("plan " + lift + " --seed 3 --quiet --out " + other, &err), 0) << err;
  ASSERT_EQ(testing::run_cli("render " + lift + " " + motion + " --beside " + other + " --out " + dir +
                                 "/beside.html --samples 5000 --plot torques=" + dir + "/beside_torques.svg",
                             &err),
            0)
      << err;
  EXPECT_NE(testing::read_text(dir + "/beside.html").find("class=\"beside\""), std::string::npos);
  EXPECT_NE(testing::read_text(dir + "/beside_torques.svg").find("class=\"beside\""), std::string::npos);
  const std::string throw_plan = dir + "/render_throw.json";
  ASSERT_EQ(testing::run_cli("plan " + problem_path("five_bar_throw") + " --quiet --out " + throw_plan, &err), 0);
  EXPECT_EQ(testing::run_cli("render " + lift + " " + motion + " --beside " + throw_plan + " --out " + dir +
                                 "/x.html --samples 5000",
                             &err),
            2);
  EXPECT_NE(err.find("render_throw.json"), std::string::npos) << err;
  EXPECT_NE(err.find("trajectory is for 'five_bar'"), std::string::npos) << err;
  EXPECT_EQ(testing::run_cli("render " + lift + " " + motion + " --beside " + other + " --out " + other, &err), 2);
}

TEST(WorkspaceCommand, DrawsAndNeedsAnEndEffector) {
  const std::string dir = testing::test_dir();
  std::string err;
  ASSERT_EQ(testing::run_cli("workspace " + testing::source_path("models/pendulum.yaml") + " --out " + dir +
                                 "/pendulum_ws.svg --samples 2000",
                             &err),
            0)
      << err;
  EXPECT_NE(testing::read_text(dir + "/pendulum_ws.svg").find("<svg"), std::string::npos);
  EXPECT_EQ(
      testing::run_cli("workspace " + testing::source_path("models/pendulum.yaml") + " --out " + dir + "/ws.txt", &err),
      2);
  EXPECT_EQ(
      testing::run_cli(
          "workspace " + testing::source_path("models/pendulum.yaml") + " --out " + dir + "/ws.svg --seed -1", &err),
      2);
  EXPECT_NE(err.find("--seed"), std::string::npos) << err;
  const std::string no_ee = dir + "/no_ee.yaml";
  std::string text = testing::read_text(testing::source_path("models/pendulum.yaml"));
  text = text.substr(0, text.find("end_effector:"));
  { std::ofstream(no_ee) << text; }
  EXPECT_EQ(testing::run_cli("workspace " + no_ee + " --out " + dir + "/ws.svg --samples 2000", &err), 2);
  EXPECT_NE(err.find("end_effector"), std::string::npos) << err;
}

TEST(WorkspaceCommand, DrawsTheObstaclesOfAProblem) {
  const std::string dir = testing::test_dir();
  const std::string five_bar = testing::source_path("models/five_bar.yaml");
  std::string err;
  ASSERT_EQ(testing::run_cli("workspace " + five_bar + " --out " + dir + "/cell.svg --samples 2000 --obstacles " +
                                 problem_path("five_bar_throw_obstacle"),
                             &err),
            0)
      << err;
  EXPECT_NE(testing::read_text(dir + "/cell.svg").find("<title>crate</title>"), std::string::npos);
  EXPECT_EQ(testing::run_cli("workspace " + five_bar + " --out " + dir + "/cell.svg --samples 2000 --obstacles " +
                                 problem_path("four_bar_lift"),
                             &err),
            2);
  EXPECT_NE(err.find("--obstacles"), std::string::npos) << err;
}

TEST(TrackCommand, TracksAndReplaysWithBothEngines) {
  const std::string dir = testing::test_dir();
  const std::string plan = dir + "/track_plan.json", out = dir + "/tracked.json";
  const std::string lift = problem_path("four_bar_lift");
  std::string err;
  // Planned for execution: a fifth of every limit left for feedback (docs/EXECUTION.md).
  ASSERT_EQ(testing::run_cli("plan " + lift + " --seed 3 --quiet --effort-reserve 0.2 --out " + plan, &err), 0) << err;
  EXPECT_EQ(testing::run_cli("plan " + lift + " --effort-reserve 1 --out " + plan + ".never", &err), 2);
  EXPECT_NE(err.find("--effort-reserve"), std::string::npos) << err;
#ifdef KINOATLAS_TEST_MUJOCO
  const std::vector<std::string> engines = {"kinoatlas", "mujoco"};
#else
  const std::vector<std::string> engines = {"kinoatlas"};
  EXPECT_EQ(testing::run_cli("track " + lift + " " + plan + " --out " + out + " --engine mujoco", &err), 2);
  EXPECT_NE(err.find("--engine: mujoco is not built in"), std::string::npos) << err;
#endif
  for (const std::string& engine : engines) {
    ASSERT_EQ(testing::run_cli("track " + lift + " " + plan + " --out " + out + " --engine " + engine +
                                   " --mass-error 0.1 --initial-error 0.01",
                               &err),
              0)
        << err;
    const nlohmann::json t = read_json(out);
    EXPECT_EQ(t["engine"], engine);
    EXPECT_LE(t["tracking"]["max_error"].get<double>(), 0.0101);
    ASSERT_EQ(testing::run_cli("replay " + lift + " " + plan + " --out " + out + " --engine " + engine, &err), 0)
        << err;
  }
  EXPECT_EQ(testing::run_cli("track " + lift + " " + plan + " --out " + out + " --engine bullet", &err), 2);
  EXPECT_NE(err.find("unknown engine 'bullet'"), std::string::npos) << err;
  EXPECT_EQ(testing::run_cli("track " + lift + " " + plan + " --out " + out + " --seed -4", &err), 2);
  EXPECT_NE(err.find("--seed"), std::string::npos) << err;
  EXPECT_EQ(testing::run_cli("track " + lift + " " + plan + " --out " + out + " --kp -5", &err), 2);
  EXPECT_NE(err.find("--kp"), std::string::npos) << err;
  EXPECT_EQ(testing::run_cli("track " + lift + " " + plan + " --out " + out + " --step 0", &err), 2);
  EXPECT_NE(err.find("--step"), std::string::npos) << err;
}

// One version everywhere: the program's, the library's and the changelog's
// newest entry (the Python module's: tests/python).
TEST(VersionOption, PrintsTheLibraryVersionTheChangelogNames) {
  const std::string out = testing::test_dir() + "/kinoatlas_version_" + std::to_string(::getpid()) + ".txt";
  ASSERT_EQ(testing::run_cli("--version > " + out), 0);
  EXPECT_EQ(testing::read_text(out), std::string("kinoatlas ") + library_version() + "\n");
  std::remove(out.c_str());
  const std::string changelog = testing::read_text(testing::source_path("CHANGELOG.md"));
  const std::size_t entry = changelog.find("\n## ");
  ASSERT_NE(entry, std::string::npos) << "no version entry in CHANGELOG.md";
  EXPECT_EQ(changelog.substr(entry + 4, changelog.find('\n', entry + 4) - entry - 4), library_version());
}

}  // namespace
}  // namespace kinoatlas
