// kinoatlas render: a plan as a page (HTML) or a figure (SVG); kinoatlas
// workspace: a model's workspace and forward-singularity loci.
#include "cli_common.hpp"

#include <kinoatlas/core/output_file.hpp>
#include <kinoatlas/view/figures.hpp>
#include <kinoatlas/model/model_io.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <limits>
#include <iostream>
#include <memory>

namespace kinoatlas::cli {

namespace {

struct RenderOptions {
  std::string problem, trajectory, out, beside;
  int frames = 8;
  std::vector<std::string> plots;  // KIND or KIND=FILE
  int samples = ReachableRegionSettings{}.configuration_samples;
};

std::string extension_of(const std::string& path) { return std::filesystem::path(path).extension().string(); }

void wrote(const std::string& what, const std::string& path) { std::cout << what << ": " << path << '\n'; }

// --plot KIND or KIND=FILE: the kind and the file it is written to.
std::pair<std::string, std::string> plot_output(const std::string& plot, const std::string& out) {
  const std::size_t eq = plot.find('=');
  const std::string kind = plot.substr(0, eq);
  if (std::find(kPlotKinds.begin(), kPlotKinds.end(), kind) == kPlotKinds.end())
    throw InputError("command line", 0, "--plot",
                     fmt::format("unknown plot '{}' ({})", kind, fmt::join(kPlotKinds, ", ")));
  const std::filesystem::path folder = std::filesystem::path(out).parent_path();
  return {kind, eq == std::string::npos ? (folder / (kind + ".svg")).string() : plot.substr(eq + 1)};
}

int run_render(const RenderOptions& o) {
  const std::string ext = extension_of(o.out);
  if (ext != ".html" && ext != ".svg")
    throw InputError("command line", 0, "--out",
                     "'" + o.out + "': the extension chooses the output, .html (page) or .svg (strip)");
  std::vector<OutputPath> paths{{"--out", o.out}};
  for (const std::string& plot : o.plots) paths.push_back({"--plot", plot_output(plot, o.out).second});
  const Problem problem = load_problem(o.problem);
  std::vector<std::string> inputs = problem_inputs(problem);
  inputs.push_back(o.trajectory);
  if (!o.beside.empty()) inputs.push_back(o.beside);
  require_writable_outputs(paths, inputs);
  const TrajectoryFile file = read_trajectory_file(o.trajectory);
  const Trajectory& trajectory = file.trajectory;
  const std::optional<Trajectory> beside =
      o.beside.empty() ? std::nullopt : std::optional(read_trajectory_file(o.beside).trajectory);
  std::vector<OutputText> outputs;
  try {
    outputs.push_back({o.out, render_figure(problem, trajectory, file.stats ? &*file.stats : nullptr, ext,
                                            {o.frames, o.samples, beside ? &*beside : nullptr})});
  } catch (const InputError& e) {
    rethrow_as_option(e, {{"frames", "--frames"}, {"samples", "--samples"}});
  }
  MotionFigures motion = o.plots.empty() ? MotionFigures{} : describe_motion(problem, trajectory);
  if (beside && !o.plots.empty()) add_beside(motion, describe_motion(problem, *beside));
  for (const std::string& plot : o.plots) {
    const auto [kind, path] = plot_output(plot, o.out);
    outputs.push_back({path, render_plot_svg(motion, kind, "--plot")});
  }
  write_files_atomically(outputs);
  wrote(ext == ".html" ? "page" : "strip", o.out);
  for (std::size_t i = 1; i < outputs.size(); ++i) wrote("plot", outputs[i].path);
  return kExitOk;
}

struct WorkspaceOptions {
  std::string model, out, obstacles;
  int samples = ReachableRegionSettings{}.configuration_samples;
  std::uint64_t seed = 1;
};

int run_workspace(const WorkspaceOptions& o) {
  if (extension_of(o.out) != ".svg")
    throw InputError("command line", 0, "--out", "'" + o.out + "': the workspace is written as .svg");
  const Model model = load_model(o.model);
  std::vector<std::string> inputs{model.source};
  std::vector<Obstacle> obstacles;
  if (!o.obstacles.empty()) {
    const Problem cell = load_problem(o.obstacles);
    if (cell.model.name != model.name)
      throw InputError(
          "command line", 0, "--obstacles",
          fmt::format("'{}' is a problem for model '{}', not '{}'", o.obstacles, cell.model.name, model.name));
    obstacles = cell.obstacles;
    inputs = problem_inputs(cell);
    inputs.push_back(model.source);
  }
  require_writable_outputs({{"--out", o.out}}, inputs);
  ReachableRegionSettings settings = region_settings_for(o.samples);
  settings.seed = o.seed;
  const ReachableRegion workspace = compute_reachable_region(model, settings);
  write_file_atomically(o.out, render_workspace_svg(model, workspace, obstacles));
  std::size_t points = 0;
  for (const SingularityLocus& locus : workspace.loci) points += locus.points.size();
  wrote(fmt::format("workspace ({} singular points in {} working mode(s))", points, workspace.loci.size()), o.out);
  return kExitOk;
}

}  // namespace

Command add_render(CLI::App& app) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* sub =
      app.add_subcommand("render", "Draw a trajectory: a self-contained page (.html) or a strip of snapshots (.svg).");
  sub->add_option("problem", o->problem, "Problem file (YAML)")->required();
  sub->add_option("trajectory", o->trajectory, "Trajectory file (JSON)")->required();
  sub->add_option("--out", o->out, "Output: .html for the page, .svg for the strip")->required();
  sub->add_option("--frames", o->frames, "Snapshots in the strip, 1 to 100 (default 8)")
      ->check(whole_number_in(1, 100));
  sub->add_option("--plot", o->plots,
                  "Also write a plot: torques, singularity, velocities, energy or clearance, as KIND "
                  "(KIND.svg next to --out) or KIND=FILE; repeatable");
  sub->add_option("--samples", o->samples,
                  "Random configurations for the workspace and loci, 1000 to 2000000 (default 200000)")
      ->check(whole_number_in(1000, 2000000));
  sub->add_option("--beside", o->beside,
                  "Another motion of the problem (JSON) drawn beside this one, dashed: e.g. the plan an optimized "
                  "motion came from");
  return {sub, [o] { return run_render(*o); }};
}

Command add_workspace(CLI::App& app) {
  auto o = std::make_shared<WorkspaceOptions>();
  CLI::App* sub =
      app.add_subcommand("workspace", "Draw a model's end-effector workspace and forward-singularity loci (.svg).");
  sub->add_option("model", o->model, "Mechanism file (YAML)")->required();
  sub->add_option("--out", o->out, "Output figure (.svg)")->required();
  sub->add_option("--obstacles", o->obstacles, "Also draw the obstacles of this problem file (of the same model)");
  sub->add_option("--samples", o->samples, "Random configurations, 1000 to 2000000 (default 200000)")
      ->check(whole_number_in(1000, 2000000));
  sub->add_option("--seed", o->seed, "Random seed, 0 to 2^63 - 1 (default 1)")->check(whole_number_in(0, kMaxSeed));
  return {sub, [o] { return run_workspace(*o); }};
}

}  // namespace kinoatlas::cli
