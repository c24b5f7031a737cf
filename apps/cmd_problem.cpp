// kinoatlas problem: what a problem file amounts to once loaded.
#include "cli_common.hpp"

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace kinoatlas::cli {

namespace {

struct ProblemOptions {
  std::string problem;
  bool print_states = false;
};

std::string numbers(const VecX& x) {
  std::string text = "[";
  for (int i = 0; i < x.size(); ++i) text += fmt::format("{}{:.17g}", i ? ", " : "", x[i]);
  return text + "]";
}

// The states as the problem file would give them in joint space, so that
// they can be pasted back (task-space states become q and v).
void print_states(const Problem& p) {
  std::cout << fmt::format("# {} coordinates: {}\n", p.model.name, fmt::join(p.model.coordinate_names(), ", "));
  const struct {
    const char* key;
    const VecX& q;
    const VecX& v;
  } states[] = {{"start", p.start_q, p.start_v}, {"goal", p.goal_q, p.goal_v}};
  for (const auto& s : states) std::cout << s.key << ":\n  q: " << numbers(s.q) << "\n  v: " << numbers(s.v) << "\n";
}

int run_problem(const ProblemOptions& o) {
  const Problem p = load_problem(o.problem);
  const int rows = p.model.rows_per_loop() * static_cast<int>(p.model.loops.size());
  std::cout << fmt::format(
      "kinoatlas problem {}: model '{}' ({}, {} coordinates, {} loop(s): {} of {} closure rows "
      "independent, {} degree(s) of freedom, {} actuated)\n",
      o.problem, p.model.name, p.model.spatial ? "spatial" : "planar", p.model.nq(), p.model.loops.size(), p.model.ne(),
      rows, p.model.dof(), p.model.na());
  if (o.print_states) print_states(p);
  return kExitOk;
}

}  // namespace

Command add_problem(CLI::App& app) {
  auto o = std::make_shared<ProblemOptions>();
  CLI::App* sub = app.add_subcommand(
      "problem", "Load a problem file and say what it amounts to (the model's rows, the joint states).");
  sub->add_option("problem", o->problem, "Problem file (YAML)")->required();
  sub->add_flag("--print-states", o->print_states,
                "Print the start and goal joint states (q, v), as a problem file gives them");
  return {sub, [o] { return run_problem(*o); }};
}

}  // namespace kinoatlas::cli
