// kinoatlas: the command line. A thin layer over the library: parse options,
// call the API, turn errors into one line and an exit code (docs/CLI.md):
// 0 success, 1 the task was not achieved, 2 bad input, 3 internal error.

#include "cli_common.hpp"

#include <kinoatlas/core/version.hpp>

#include <algorithm>
#include <iostream>
#include <new>
#include <string>

int main(int argc, char** argv) {
  using namespace kinoatlas::cli;
  CLI::App app{
      "kinoatlas: dynamic motion planning for closed-chain robots that never crosses a "
      "forward singularity.\nExit codes: 0 success, 1 task not achieved, 2 bad input, "
      "3 internal error."};
  app.set_version_flag("--version", std::string("kinoatlas ") + kinoatlas::library_version());
  app.require_subcommand(1);
  const Command commands[] = {add_simulate(app), add_plan(app),      add_check(app), add_bench(app),
                              add_render(app),   add_workspace(app), add_track(app), add_replay(app),
                              add_problem(app),  add_export(app),    add_model(app), add_optimize(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // CLI11's message in the one-line form of every other input error.
    std::string message = e.what();
    std::replace(message.begin(), message.end(), '\n', ' ');  // CLI11's own line breaks
    std::cerr << "kinoatlas: error: command line: " << kinoatlas::cli::one_line(message)
              << " (--help lists the options)\n";
    return kExitBadInput;
  }
  try {
    for (const Command& command : commands)
      if (command.app->parsed()) return command.run();
  } catch (const kinoatlas::InputError& e) {
    std::cerr << "kinoatlas: error: " << kinoatlas::cli::one_line(e.what()) << '\n';
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    // The size asked for, not a bug: say which options set it.
    std::cerr << "kinoatlas: error: out of memory (fewer --jobs, a smaller planner.max_nodes or --samples)\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "kinoatlas: internal error: " << kinoatlas::cli::one_line(e.what()) << '\n';
    return kExitInternal;
  }
  return kExitInternal;
}
