#pragma once
// Shared pieces of the command-line program.

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/core/output_file.hpp>
#include <kinoatlas/io/trajectory_file.hpp>
#include <kinoatlas/model/model.hpp>
#include <kinoatlas/planning/problem_io.hpp>

#include <CLI/CLI.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace kinoatlas::cli {

// Exit codes (docs/CLI.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;  // task not achieved
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitInternal = 3;

// "1.5,-2,0" -> vector; InputError naming `option` on anything else.
VecX parse_list(const std::string& text, const std::string& option);

// CLI11 checks of a number option: the text must be a number as a whole,
// finite, in [lo, hi] (or (0, hi] for positive_up_to; a whole number for
// whole_number_in, never clamped). CLI11 reports a failure with the option's
// name, as one line (main).
CLI::Validator number_in(double lo, double hi);
CLI::Validator positive_up_to(double hi);
CLI::Validator whole_number_in(long long lo, long long hi);
inline constexpr long long kMaxSeed = 9223372036854775807LL;  // 2^63 - 1

// "1-20" or "3" or "1,4,7" -> seeds (at most kMaxSeeds of them).
inline constexpr std::uint64_t kMaxSeeds = 100000;
std::vector<std::uint64_t> parse_seeds(const std::string& text, const std::string& option);

// A problem's files, which no output may replace: the problem and its model.
inline std::vector<std::string> problem_inputs(const Problem& p) { return {p.source, p.model.source}; }

// The trajectory of a trajectory file (see read_trajectory_file).
inline Trajectory read_trajectory(const std::string& path) { return read_trajectory_file(path).trajectory; }

using OptionFields = std::vector<std::pair<std::string, std::string>>;  // field -> option

// The library's InputError about one of its settings (from `file`, "" for
// settings not read from a file; a field listed in `options`) again, naming
// the command-line option instead; any other error unchanged.
[[noreturn]] void rethrow_as_option(const InputError& error, const OptionFields& options, const std::string& file = "");

// validate_problem after the command line's overrides: a value out of its
// range names the option that set it (`overrides`: the options given).
void validate_overrides(const Problem& problem, const OptionFields& overrides);

// A planner kind named on the command line, built into this kinoatlas
// (InputError naming `option` otherwise).
PlannerKind planner_option(const std::string& name, const char* option);
/// The objective an option names (time or effort); InputError naming the option otherwise.
Objective objective_option(const std::string& name, const char* option);

// A message as one printable line: control characters (a newline in a name,
// a key or a path) written as escapes, so one error stays one line.
std::string one_line(const std::string& message);

// Each command registers its sub-command and options and returns it with
// the function that runs it once parsed.
struct Command {
  CLI::App* app;
  std::function<int()> run;
};
Command add_simulate(CLI::App& app);
Command add_plan(CLI::App& app);
Command add_check(CLI::App& app);
Command add_bench(CLI::App& app);
Command add_render(CLI::App& app);
Command add_workspace(CLI::App& app);
Command add_track(CLI::App& app);
Command add_replay(CLI::App& app);
Command add_problem(CLI::App& app);
Command add_export(CLI::App& app);
Command add_model(CLI::App& app);
Command add_optimize(CLI::App& app);

}  // namespace kinoatlas::cli
