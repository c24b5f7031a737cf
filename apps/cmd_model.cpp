// kinoatlas model: a model file (YAML or MJCF) as read.
#include "cli_common.hpp"

#include <kinoatlas/execution/mjcf_export.hpp>
#include <kinoatlas/model/model_io.hpp>

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace kinoatlas::cli {

namespace {

struct ModelOptions {
  std::string model, yaml, mjcf, pose_from;
};

std::string limits(const Joint& j) {
  std::string text = fmt::format("velocity <= {:g}", j.velocity_limit);
  if (j.lower && j.upper) text += fmt::format(", position in [{:g}, {:g}]", *j.lower, *j.upper);
  if (j.actuated) text += fmt::format(", effort <= {:g}", j.effort_limit);
  return text;
}

void print_model(const Model& m) {
  double mass = 0.0;
  for (const Body& b : m.bodies) mass += b.mass;
  std::cout << fmt::format(
      "model '{}' from {}: {}, {} coordinates, {} loop(s), {} degree(s) of freedom, total mass "
      "{:.6g} kg, gravity [{:g}, {:g}, {:g}]\n",
      m.name, m.source, m.spatial ? "spatial" : "planar", m.nq(), m.loops.size(), m.dof(), mass, m.gravity.x(),
      m.gravity.y(), m.gravity.z());
  for (int j = 0; j < m.nq(); ++j) {
    const Joint& joint = m.joints[j];
    std::cout << fmt::format("  q[{}] {}: {} {} -> {}{}; {}\n", j, joint.name,
                             joint.type == JointType::revolute ? "revolute" : "prismatic", m.links[joint.parent].name,
                             m.links[joint.child].name, joint.actuated ? ", actuated" : "", limits(joint));
  }
  for (std::size_t l = 0; l < m.loops.size(); ++l) {
    std::vector<std::string> names;
    for (const PathStep& s : m.loops[l]) names.push_back(m.joints[s.joint].name);
    std::cout << fmt::format("  loop {}: {}\n", l, fmt::join(names, " "));
  }
}

int run_model(const ModelOptions& o) {
  std::vector<OutputPath> paths;
  if (!o.yaml.empty()) paths.push_back({"--yaml", o.yaml});
  if (!o.mjcf.empty()) paths.push_back({"--mjcf", o.mjcf});
  require_writable_outputs(paths, {o.model, o.pose_from});
  const Model model = load_model(o.model);
  print_model(model);
  std::vector<OutputText> outputs;
  if (!o.yaml.empty()) outputs.push_back({o.yaml, model_file_text(o.model)});
  if (!o.mjcf.empty()) {
    if (o.pose_from.empty())
      throw InputError("", 0, "--pose-from",
                       "--mjcf needs a problem whose start closes the loops (MuJoCo compiles "
                       "the connects there)");
    const Problem problem = load_problem(o.pose_from);
    if (problem.model.coordinate_names() != model.coordinate_names())
      throw InputError(o.pose_from, 0, "model", "is not the model's problem (other coordinates)");
    outputs.push_back({o.mjcf, model_mjcf(model, problem.start_q)});
  }
  write_files_atomically(outputs);
  return kExitOk;
}

}  // namespace

Command add_model(CLI::App& app) {
  auto o = std::make_shared<ModelOptions>();
  CLI::App* sub = app.add_subcommand(
      "model", "Read a model (YAML, or MJCF: .xml) and print it as read: coordinates, loops, actuators and limits.");
  sub->add_option("model", o->model, "Model file (YAML, or MJCF .xml/.mjcf)")->required();
  sub->add_option("--yaml", o->yaml, "Write it as a kinoatlas model file (an MJCF model as imported)");
  sub->add_option("--mjcf", o->mjcf, "Write it as MJCF (docs/MJCF.md), posed at --pose-from's start");
  sub->add_option("--pose-from", o->pose_from, "Problem of this model whose start state poses the MJCF");
  return {sub, [o] { return run_model(*o); }};
}

}  // namespace kinoatlas::cli
