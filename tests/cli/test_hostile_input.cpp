// Hostile input: one test per class of failure the mutation
// fuzzer found. Each input must get an InputError (exit 2 and one line
// naming file, line and field), never an internal error, a hang, a
// non-finite number, a wrong verdict or a destroyed file.

#include "test_support.hpp"

#include <kinoatlas/core/output_file.hpp>
#include <kinoatlas/planning/plan_result.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <unistd.h>
#include <sys/wait.h>
#include <signal.h>

namespace kinoatlas {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string scratch(const std::string& name) { return testing::test_dir() + "/hostile_" + name; }

void write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// The error of `read` on bad input: an InputError, whose text is returned.
template <typename Read>
std::string input_error(Read read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
    return "";
  }
  ADD_FAILURE() << "accepted";
  return "";
}

std::string problem_text(const std::string& name) {
  std::string text = testing::read_text(testing::source_path("problems/" + name + ".yaml"));
  const std::string rel = "model: ../models/";
  text.replace(text.find(rel), rel.size(), "model: " + testing::source_path("models/"));
  return text;
}

std::string with(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

// A planned swing-up of the pendulum, as a file and as JSON (made once).
const std::string& pendulum_plan() {
  static const std::string path = [] {
    const std::string out = scratch("pendulum_plan.json");
    std::string err;
    EXPECT_EQ(testing::run_cli(
                  "plan " + testing::source_path("problems/pendulum_swing_up.yaml") + " --quiet --out " + out, &err),
              0)
        << err;
    return out;
  }();
  return path;
}
json plan_json_doc() { return json::parse(testing::read_text(pendulum_plan())); }

std::string one_line(const std::string& err) {
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(err.rfind("kinoatlas: error: ", 0), 0u) << err;
  return err;
}

// 1. What the libraries underneath throw on odd input reaches the user as an InputError.
TEST(HostileInput, LibraryExceptionsBecomeInputErrors) {
  const std::string model = testing::read_text(testing::source_path("models/pendulum.yaml"));
  EXPECT_NE(
      input_error([&] { parse_model("{[1, 2]: [0, 0]}", "m.yaml"); }).find("m.yaml:1: (syntax): a key must be a name"),
      std::string::npos);
  EXPECT_NE(input_error([&] {
              parse_model("name: p\n\xff\xfe: 1\n", "m.yaml");
            }).find("m.yaml:2: (encoding): not valid UTF-8"),
            std::string::npos);
  EXPECT_NE(input_error([&] { parse_model(std::string(3000, '[') + std::string(3000, ']'), "m.yaml"); }).find("m.yaml"),
            std::string::npos);
  // Every point at the origin: the loops' Jacobian has no rank at the start.
  std::string text = problem_text("five_bar_throw");
  std::string degenerate = std::regex_replace(testing::read_text(testing::source_path("models/five_bar.yaml")),
                                              std::regex(R"(\[-?[0-9.]+, -?[0-9.]+\])"), "[0.0, 0.0]");
  write(scratch("degenerate.yaml"), degenerate);
  text = with(text, testing::source_path("models/five_bar.yaml"), scratch("degenerate.yaml"));
  EXPECT_NE(input_error([&] { parse_problem(text, "p.yaml", "."); }).find("p.yaml:7: start."), std::string::npos);
  EXPECT_NE(input_error([&] {
              parse_problem(
                  with(problem_text("pendulum_swing_up"), "goal_tolerance: 0.1", "model2: x\ngoal_tolerance: 0.1"),
                  "p.yaml", ".");
            }).find("unknown field"),
            std::string::npos);
  EXPECT_NE(input_error([&] {
              parse_problem("model: " + std::string(5000, 'a') + "\n", "p.yaml", ".");
            }).find("p.yaml:1: model: model file"),
            std::string::npos);
  // Trajectory files: numbers beyond double, wrong types, missing parts, a directory.
  const std::string plan = testing::read_text(pendulum_plan());
  for (const auto& [from, to, field] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"\"t\": 0.0", "\"t\": 1e400", "(syntax)"},
           {"\"format\": \"kinoatlas.trajectory.v1\"", "\"format\": 1", "format"},
           {"\"planning_time_s\": ", "\"planning_time_s\": \"soon\", \"x\": ", "stats.planning_time_s"}}) {
    const std::string text = with(plan, from, to);
    const std::string error = input_error([&] { parse_trajectory_file(text, "t.json"); });
    EXPECT_NE(error.find("t.json: " + field), std::string::npos) << error;
  }
  json doc = plan_json_doc();
  doc["junction"] = {{"index", "3"}, {"gap", 0.0}};
  EXPECT_NE(input_error([&] { parse_trajectory_file(doc.dump(), "t.json"); }).find("junction.index"),
            std::string::npos);
  doc["junction"] = {{"index", 3}};
  EXPECT_NE(input_error([&] { parse_trajectory_file(doc.dump(), "t.json"); }).find("junction.gap: missing"),
            std::string::npos);
  EXPECT_NE(input_error([&] { read_trajectory_file(testing::test_dir()); }).find("not a regular file"),
            std::string::npos);
  std::string err;
  EXPECT_EQ(testing::run_cli(
                "check " + testing::source_path("problems/pendulum_swing_up.yaml") + " " + testing::test_dir(), &err),
            2);
  one_line(err);
}

// A regular file whose read the system refuses (/proc/self/mem: an I/O
// error at offset 0) is an input error naming the file and the reason.
TEST(HostileInput, AFileWhoseReadFailsIsNamedWithTheSystemsReason) {
  if (!fs::is_regular_file("/proc/self/mem")) GTEST_SKIP() << "no /proc";
  const std::string error = input_error([] { load_problem("/proc/self/mem"); });
  EXPECT_NE(error.find("/proc/self/mem: cannot read the file (Input/output error)"), std::string::npos) << error;
  EXPECT_NE(input_error([] { read_trajectory_file("/proc/self/mem"); }).find("/proc/self/mem"), std::string::npos);
  std::string err;
  EXPECT_EQ(
      testing::run_cli("check " + testing::source_path("problems/pendulum_swing_up.yaml") + " /proc/self/mem", &err),
      2);
  EXPECT_NE(one_line(err).find("/proc/self/mem"), std::string::npos);
}

// Names reach pages and drawings: a control character in one is refused
// where it is read (an SVG with one was not well-formed XML). Whatever a
// message echoes (a key, a path) is printed as one line, control
// characters escaped.
TEST(HostileInput, ControlCharactersInNamesAndMessages) {
  const std::string obstacle = with(problem_text("five_bar_throw_obstacle"), "name: crate", "name: \"cr\\x01ate\"");
  const std::string error = input_error([&] { parse_problem(obstacle, "p.yaml", "."); });
  EXPECT_NE(error.find("obstacles[0].name: contains the control character U+0001"), std::string::npos) << error;
  const std::string model = testing::read_text(testing::source_path("models/pendulum.yaml"));
  EXPECT_NE(input_error([&] {
              parse_model(with(model, "name: rod", "name: \"r\\nod\""), "m.yaml");
            }).find("control character U+000A"),
            std::string::npos);
  write(scratch("key.yaml"), with(problem_text("pendulum_swing_up"), "goal_tolerance: 0.1",
                                  "\"x\\nkinoatlas: error: forged\": 1\ngoal_tolerance: 0.1"));
  std::string err;
  EXPECT_EQ(testing::run_cli("problem " + scratch("key.yaml"), &err), 2);
  EXPECT_NE(one_line(err).find("x\\nkinoatlas: error: forged"), std::string::npos) << err;
}

// An interrupt while the outputs are being written leaves no temporary
// behind: the writing finishes (or is undone) first, then the signal takes
// the process. A child writes 200 MB and is sent SIGINT as soon as its
// temporary appears.
TEST(HostileInput, AnInterruptWhileWritingLeavesNoTemporary) {
  const std::string dir = scratch("interrupted_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string text(200u << 20, 'x');
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    write_files_atomically({{dir + "/out.json", text}});
    _exit(0);
  }
  const auto temporaries = [&] {
    int n = 0;
    for (const auto& entry : fs::directory_iterator(dir))
      n += entry.path().filename().string().rfind(".out.json.", 0) == 0;
    return n;
  };
  for (int i = 0; i < 20000 && temporaries() == 0; ++i) usleep(100);
  kill(child, SIGINT);
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << status;
  EXPECT_EQ(temporaries(), 0);
  if (fs::exists(dir + "/out.json")) {
    EXPECT_EQ(fs::file_size(dir + "/out.json"), text.size());
  }
  fs::remove_all(dir);
}

// A file name with a NUL in it is refused, not cut at the NUL (Python's
// strings may hold one).
TEST(HostileInput, AFileNameWithANulIsRefused) {
  const std::string lift = testing::source_path("problems/four_bar_lift.yaml");
  const std::string error = input_error([&] { load_problem(lift + std::string("\0junk", 5)); });
  EXPECT_NE(error.find("a file name may not contain a NUL character"), std::string::npos) << error;
  EXPECT_NE(input_error([&] {
              write_files_atomically({{scratch("out.json") + std::string("\0x", 2), "{}"}});
            }).find("NUL"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(scratch("out.json")));
}

// An option's error names the option, not the problem file's field it
// overrides (--threads with an OMPL planner named planner.threads).
TEST(HostileInput, AnOverridingOptionIsBlamedAsTheOption) {
  if (!planner_available(PlannerKind::ompl_kpiece)) GTEST_SKIP() << "built without OMPL";
  std::string err;
  EXPECT_EQ(testing::run_cli("plan " + testing::source_path("problems/pendulum_swing_up.yaml") +
                                 " --threads 2 --planner ompl-kpiece --out " + scratch("ompl_threads.json"),
                             &err),
            2);
  EXPECT_NE(one_line(err).find("kinoatlas: error: command line: --threads: ompl-kpiece runs on one thread"),
            std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(scratch("ompl_threads.json")));
}

// 2. Duplicate keys and second documents are refused at the duplicate's line.
TEST(HostileInput, DuplicateKeysAndSecondDocuments) {
  const std::string model = testing::read_text(testing::source_path("models/pendulum.yaml"));
  const std::string duplicated = with(model, "mass: ", "mass: -1\n    mass: ");
  const std::string error = input_error([&] { parse_model(duplicated, "m.yaml"); });
  EXPECT_NE(error.find("mass: duplicate key (first given at line"), std::string::npos) << error;
  EXPECT_NE(input_error([&] { parse_model(model + "\n---\nname: other\n", "m.yaml"); }).find("a second YAML document"),
            std::string::npos);
  // yaml-cpp's LoadAll never returns on this (libFuzzer found it).
  EXPECT_NE(input_error([&] { parse_model(",h$:# ", "m.yaml"); }).find("m.yaml:1: (syntax)"), std::string::npos);
  const std::string plan = testing::read_text(pendulum_plan());
  EXPECT_NE(input_error([&] {
              parse_trajectory_file(with(plan, "\"success\"", "\"model\": \"x\", \"success\""), "t.json");
            }).find("t.json: model: duplicate key"),
            std::string::npos);
  // Aliases may not multiply the document (a "billion laughs").
  std::string laughs = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (char c = 'b'; c <= 'j'; ++c)
    laughs += fmt::format("{0}: &{0} [*{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}]\n", c, char(c - 1));
  EXPECT_NE(input_error([&] { parse_model(laughs, "m.yaml"); }).find("(aliases)"), std::string::npos);
}

// 3. Work without bound is refused before it starts (or bounded by its budget).
TEST(HostileInput, UnboundedWorkIsRefused) {
  const std::string base = problem_text("five_bar_throw");
  for (const auto& [from, to, field] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"  step: 0.01", "  step: 1e-9", "planner.step"},
           {"  action_time: 0.1", "  action_time: 1e308", "planner.action_time"},
           {"  actions_per_extension: 4", "  actions_per_extension: 1000000000", "planner.actions_per_extension"},
           {"  actions_per_extension: 4", "  actions_per_extension: 4\n  simulated_actions: -1",
            "planner.simulated_actions"},
           {"  actions_per_extension: 4", "  actions_per_extension: 4\n  simulated_actions: 65",
            "planner.simulated_actions"}}) {
    const std::string text = with(base, from, to);
    const std::string error = input_error([&] { parse_problem(text, "p.yaml", "."); });
    EXPECT_NE(error.find(field), std::string::npos) << error;
  }
  const Model pendulum = testing::shipped_model("pendulum");
  SimulationRequest request;
  request.q0 = VecX::Zero(1);
  request.v0 = VecX::Zero(1);
  request.u = VecX::Zero(1);
  request.duration = 1e308;
  EXPECT_NE(input_error([&] { simulate(pendulum, request); }).find("duration"), std::string::npos);
  request.duration = 100;
  request.step = 1e-9;
  EXPECT_NE(input_error([&] { simulate(pendulum, request); }).find("step"), std::string::npos);
  request.step = 1e-5;  // in range, but 1e7 samples
  EXPECT_NE(input_error([&] { simulate(pendulum, request); }).find("more than 1e+06 steps"), std::string::npos);
  // check: two samples 4e5 s apart are 2e9 steps of re-simulation.
  const Problem problem = testing::shipped_problem("pendulum_swing_up");
  Trajectory far = read_trajectory_file(pendulum_plan()).trajectory;
  far.samples.back().t = 4e5;
  EXPECT_NE(input_error([&] { check_trajectory(problem, far); }).find("more than the 1e+07 a check may take"),
            std::string::npos);
  TrackingSettings tiny;
  tiny.step = 1e-300;
  std::unique_ptr<SimulatedRobot> robot = make_simulated_robot("kinoatlas", problem.model);
  EXPECT_NE(input_error([&] { track(problem.model, far, *robot, tiny); }).find("step"), std::string::npos);
  std::string err;
  for (const char* option : {"--frames 1000000", "--samples 100000000"}) {
    EXPECT_EQ(testing::run_cli("render " + testing::source_path("problems/pendulum_swing_up.yaml") + " " +
                                   pendulum_plan() + " --out " + scratch("never.svg") + " " + option,
                               &err),
              2);
    EXPECT_NE(one_line(err).find(std::string(option).substr(0, std::string(option).find(' '))), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(scratch("never.svg")));
}

// 4. A state jump without time is never a pass; a repeated sample is harmless.
TEST(HostileInput, CheckFailsAJumpWithoutTime) {
  const Problem problem = testing::shipped_problem("pendulum_swing_up");
  Trajectory t = read_trajectory_file(pendulum_plan()).trajectory;
  t.junction.reset();  // the plan's own zero-length junction is checked elsewhere
  Trajectory repeated = t;
  repeated.samples.insert(repeated.samples.begin() + 5, repeated.samples[5]);
  repeated.samples[6].t = repeated.samples[5].t;
  EXPECT_TRUE(check_trajectory(problem, repeated, {.junction = 1.0}).passed())
      << format_report(check_trajectory(problem, repeated), problem);
  Trajectory instant = t;
  for (Sample& s : instant.samples) s.t = 0.0;
  const CheckReport r = check_trajectory(problem, instant);
  EXPECT_FALSE(r.passed());
  EXPECT_GT(r.max_resimulation_q, r.tolerances.resimulation_q);
}

// 5. Every option's value is checked, in the one-line form.
TEST(HostileInput, OptionsAreChecked) {
  const std::string problem = testing::source_path("problems/pendulum_swing_up.yaml");
  const std::string plan = pendulum_plan();
  std::string err;
  for (const auto& [command, option] : std::vector<std::pair<std::string, std::string>>{
           {"check " + problem + " " + plan + " --junction-tolerance -5", "--junction-tolerance"},
           {"check " + problem + " " + plan + " --junction-tolerance nan", "--junction-tolerance"},
           {"track " + problem + " " + plan + " --out " + scratch("t.json") + " --sensor-noise nan", "--sensor-noise"},
           {"track " + problem + " " + plan + " --out " + scratch("t.json") + " --mass-error 1e308", "--mass-error"},
           {"plan " + problem + " --seed 18446744073709551616", "--seed"},
           {"plan " + problem + " --out ''", "--out"},
           {"bench " + problem + " --jobs 300", "--jobs"},
           {"export " + problem + " " + plan + " --out " + scratch("t.csv") + " --rate 0", "--rate"},
           {"export " + problem + " " + plan + " --out " + scratch("t.csv") + " --rate 1e6", "--rate"},
           {"export " + problem + " " + plan + " --out " + scratch("t.xml"), "--out"},
           {"export " + problem + " " + plan + " --out " + scratch("t.csv") + " --format xml", "--format"},
           {"plan " + problem + " --bogus", "The following argument was not expected: --bogus"},
           {"bench " + problem + " --jobs", "--jobs"}}) {
    EXPECT_EQ(testing::run_cli(command, &err), 2) << command;
    EXPECT_NE(one_line(err).find("command line: " + option), std::string::npos) << command << "\n" << err;
  }
  EXPECT_FALSE(fs::exists(scratch("t.json")));
  EXPECT_FALSE(fs::exists(scratch("t.csv")));
}

// 6. Outputs: never an input, all or nothing, write errors detected.
TEST(HostileInput, OutputsNeverDestroyInputs) {
  const std::string model = scratch("pendulum.yaml");
  fs::copy_file(testing::source_path("models/pendulum.yaml"), model, fs::copy_options::overwrite_existing);
  const std::string problem = scratch("problem.yaml");
  write(problem, with(problem_text("pendulum_swing_up"), testing::source_path("models/pendulum.yaml"), model));
  const std::string plan = scratch("plan.json");
  fs::copy_file(pendulum_plan(), plan, fs::copy_options::overwrite_existing);
  const std::string model_text = testing::read_text(model), problem_text_before = testing::read_text(problem),
                    plan_text = testing::read_text(plan);
  std::string err;
  for (const std::string& command :
       {"plan " + problem + " --out " + problem, "plan " + problem + " --out " + model,
        "simulate " + model + " --q 0 --duration 0.1 --out " + model,
        "track " + problem + " " + plan + " --out " + plan, "export " + problem + " " + plan + " --out " + plan,
        "export " + problem + " " + plan + " --out " + model + " --format yaml",
        "render " + problem + " " + plan + " --out " + scratch("page.html") + " --plot torques=" + plan,
        "simulate " + model + " --q 0 --duration 0.1 --out " + scratch("s.json") + " --csv " + scratch("s.json")}) {
    EXPECT_EQ(testing::run_cli(command, &err), 2) << command;
    EXPECT_NE(one_line(err).find("command line: --"), std::string::npos) << err;
  }
  EXPECT_EQ(testing::read_text(model), model_text);
  EXPECT_EQ(testing::read_text(problem), problem_text_before);
  EXPECT_EQ(testing::read_text(plan), plan_text);
  EXPECT_EQ(testing::run_cli("export " + testing::source_path("problems/five_bar_throw.yaml") + " " + plan + " --out " +
                                 scratch("t.csv"),
                             &err),
            2);  // a plan of another model
  EXPECT_NE(err.find("model: trajectory is for 'pendulum'"), std::string::npos) << err;
  // A failure leaves nothing: an unknown plot, a CSV into a missing folder, a full disk.
  EXPECT_EQ(
      testing::run_cli("render " + problem + " " + plan + " --out " + scratch("page.html") + " --plot magic", &err), 2);
  EXPECT_EQ(testing::run_cli("simulate " + model + " --q 0 --duration 0.1 --out " + scratch("s.json") + " --csv " +
                                 scratch("nodir/s.csv"),
                             &err),
            2);
  EXPECT_NE(err.find("--csv"), std::string::npos) << err;
  EXPECT_EQ(testing::run_cli(
                "simulate " + model + " --q 0 --duration 0.1 --out " + scratch("s.json") + " --csv /dev/full", &err),
            2);
  EXPECT_NE(one_line(err).find("/dev/full: cannot write the file"), std::string::npos) << err;
  for (const char* left : {"page.html", "torques.svg", "s.json"}) EXPECT_FALSE(fs::exists(scratch(left))) << left;
  for (const auto& entry : fs::directory_iterator(testing::test_dir()))
    EXPECT_NE(entry.path().filename().string().rfind(".hostile_s.json.", 0), 0u) << "temporary left: " << entry.path();
}

// 7. Text from files reaches the page as text only.
TEST(HostileInput, PageShowsFileTextAsText) {
  const std::string hostile = "</script><script>alert(1)</script><!--";
  const std::string model = scratch("named.yaml");
  write(model, with(testing::read_text(testing::source_path("models/four_bar.yaml")), "name: four_bar",
                    "name: \"" + hostile + "\""));
  const std::string problem = scratch("named_problem.yaml");
  write(problem, with(problem_text("four_bar_lift"), testing::source_path("models/four_bar.yaml"), model));
  json doc = json::parse(testing::read_text(pendulum_plan()));
  std::string err;
  const std::string motion = scratch("named_motion.json");
  ASSERT_EQ(
      testing::run_cli("simulate " + model + " --q " +
                           "1.266103673046205,1.875488980166699,1.875488980763652,1.266103673203655 --duration 0.2 "
                           "--out " +
                           motion,
                       &err),
      0)
      << err;
  const std::string page = scratch("named.html");
  ASSERT_EQ(testing::run_cli("render " + problem + " " + motion + " --out " + page + " --samples 2000", &err), 0)
      << err;
  const std::string html = testing::read_text(page);
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_NE(html.find("&lt;/script&gt;&lt;script&gt;alert(1)"), std::string::npos);  // the title, as text
  // A statistic that is not a number is refused, not shown.
  doc["stats"]["seed"] = "</td><script>alert(1)</script>";
  write(scratch("stats.json"), doc.dump());
  EXPECT_EQ(testing::run_cli("render " + testing::source_path("problems/pendulum_swing_up.yaml") + " " +
                                 scratch("stats.json") + " --out " + scratch("stats.html"),
                             &err),
            2);
  EXPECT_NE(one_line(err).find("stats.seed"), std::string::npos);
}

// 8. Threads the system refuses are not a crash; the runs do not depend on them.
TEST(HostileInput, BenchmarkJobsAreBounded) {
  const Problem problem = testing::shipped_problem("pendulum_swing_up");
  const auto one = run_benchmark(problem, {1, 2}, 1);
  const auto many = run_benchmark(problem, {1, 2}, 300);  // clamped to the two seeds
  ASSERT_EQ(one.size(), many.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].solved, many[i].solved);
    EXPECT_EQ(one[i].stats.nodes, many[i].stats.nodes);
  }
}

// 9. What the documentation allows is accepted.
TEST(HostileInput, DocumentedValuesAreAccepted) {
  const Problem p = parse_problem(
      with(problem_text("five_bar_throw"), "  actions_per_extension: 4", "  actions_per_extension: 0"), "p.yaml", ".");
  EXPECT_EQ(p.planner.actions_per_extension, 0);  // 2 n_a (docs/PROBLEM_FORMAT.md)
  std::string text = problem_text("pendulum_swing_up");
  text = with(text, "goal:  {q: [3.141592653589793], v: [0.0]}", "goal:  {q: [0.0], v: [0.0]}");
  const PlanResult r = plan(parse_problem(text, "same.yaml", "."));
  EXPECT_TRUE(r.solved()) << r.message;
  EXPECT_TRUE(!r.gap_closing || r.gap_closing->message.find("stayed") == std::string::npos);
}

// 10. No output holds a non-finite number.
TEST(HostileInput, NoNonFiniteOutput) {
  json doc = plan_json_doc();
  doc["samples"][3]["q"][0] = 1e308;
  EXPECT_NE(input_error([&] { parse_trajectory_file(doc.dump(), "t.json"); }).find("samples[3].q"), std::string::npos);
  doc = plan_json_doc();
  doc["samples"][3]["t"] = -1e308;
  EXPECT_NE(input_error([&] { parse_trajectory_file(doc.dump(), "t.json"); }).find("samples[3].t"), std::string::npos);
  const std::regex non_finite(R"((^|[^A-Za-z0-9_])[-+]?(nan|inf)([^A-Za-z0-9_]|$))", std::regex::icase);
  const Problem problem = testing::shipped_problem("pendulum_swing_up");
  Trajectory still = read_trajectory_file(pendulum_plan()).trajectory;
  still.samples.resize(1);
  still.junction.reset();
  EXPECT_FALSE(std::regex_search(format_report(check_trajectory(problem, still), problem), non_finite));
  std::unique_ptr<SimulatedRobot> robot = make_simulated_robot("kinoatlas", problem.model);
  Trajectory two = still;
  two.samples.push_back(still.samples.front());  // two samples, no time between them: no step
  const TrackingResult executed = track(problem.model, two, *robot, {});
  EXPECT_TRUE(std::isfinite(executed.report.min_abs_det));
}

}  // namespace
}  // namespace kinoatlas
