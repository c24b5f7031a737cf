#include <kinoatlas/error.hpp>
#include <kinoatlas/model_io.hpp>
#include <kinoatlas/problem.hpp>

#include "yaml_fields.hpp"

#include <fmt/format.h>

#include <filesystem>

namespace kinoatlas {

namespace {

using detail::sub_field;
using detail::YamlFields;

struct StateFields {
  VecX q, v;
  int line = 0;
};

StateFields read_state(const YamlFields& in, const YAML::Node& root, const std::string& key,
                       const Model& model) {
  const YAML::Node node = in.require(root, key, "");
  in.require_map(node, key);
  in.allow_only(node, {"q", "v"}, key);
  StateFields s;
  s.line = node.Mark().line + 1;
  s.q = in.vector(in.require(node, "q", key), key + ".q", model.nq());
  s.v = node["v"] ? in.vector(node["v"], key + ".v", model.nq()) : VecX::Zero(model.nq());
  return s;
}

void check_state(Problem& p, VecX& q, VecX& v, const std::string& which, int line, bool project) {
  const StateOrigin origin{p.source, line, which + ".q", which + ".v"};
  for (int i = 0; i < p.model.nq(); ++i)
    if (std::abs(v[i]) > p.model.joints[i].velocity_limit)
      throw InputError(p.source, line, which + ".v",
                       fmt::format("rate of {} is {} but its limit is {}", p.model.joints[i].name,
                                   v[i], p.model.joints[i].velocity_limit));
  accept_state(p.model, q, v, origin, project);
  require_outside_margin(p.model, q, p.avoidance, origin);
}

}  // namespace

Problem load_problem(const std::string& path) {
  const YAML::Node root = detail::parse_yaml_file(path);
  const YamlFields in(path);
  in.allow_only(root, {"model", "start", "goal", "goal_tolerance", "project_states",
                       "singularity_avoidance", "planner", "atlas"},
                "");
  Problem p;
  p.source = path;
  const YAML::Node model_node = in.require(root, "model", "");
  const std::filesystem::path model_path =
      std::filesystem::path(path).parent_path() / in.text(model_node, "model");
  if (!std::filesystem::exists(model_path))
    in.fail(model_node, "model", fmt::format("model file '{}' not found", model_path.string()));
  p.model = load_model(model_path.lexically_normal().string());

  if (root["goal_tolerance"]) p.goal_tolerance = in.positive(root["goal_tolerance"], "goal_tolerance");
  const bool project = root["project_states"] && in.boolean(root["project_states"], "project_states");

  if (const YAML::Node node = root["singularity_avoidance"]) {
    in.require_map(node, "singularity_avoidance");
    in.allow_only(node, {"enabled", "margin"}, "singularity_avoidance");
    if (node["enabled"]) p.avoidance.enabled = in.boolean(node["enabled"], "singularity_avoidance.enabled");
    if (node["margin"]) p.avoidance.margin = in.positive(node["margin"], "singularity_avoidance.margin");
  }

  if (const YAML::Node node = root["planner"]) {
    const std::string f = "planner";
    in.require_map(node, f);
    in.allow_only(node, {"bidirectional", "action_time", "actions_per_extension",
                         "steering", "effort_reserve", "goal_bias", "connect_bias", "integrator", "step", "max_nodes", "time_limit", "seed",
                         "close_gap"},
                  f);
    PlannerSettings& s = p.planner;
    if (node["bidirectional"]) s.bidirectional = in.boolean(node["bidirectional"], sub_field(f, "bidirectional"));
    if (node["close_gap"]) s.close_gap = in.boolean(node["close_gap"], sub_field(f, "close_gap"));
    if (node["action_time"]) s.action_time = in.positive(node["action_time"], sub_field(f, "action_time"));
    if (node["actions_per_extension"]) {
      s.actions_per_extension = in.integer(node["actions_per_extension"], sub_field(f, "actions_per_extension"));
      if (s.actions_per_extension < 1)
        in.fail(node["actions_per_extension"], sub_field(f, "actions_per_extension"), "must be at least 1");
    }
    if (node["steering"]) {
      const std::string name = in.text(node["steering"], sub_field(f, "steering"));
      if (name == "linearised")
        s.steering = Steering::linearised;
      else if (name == "random")
        s.steering = Steering::random;
      else
        in.fail(node["steering"], sub_field(f, "steering"),
                fmt::format("unknown steering '{}' (linearised or random)", name));
    }
    if (node["effort_reserve"]) {
      s.effort_reserve = in.non_negative(node["effort_reserve"], sub_field(f, "effort_reserve"));
      if (s.effort_reserve >= 1.0)
        in.fail(node["effort_reserve"], sub_field(f, "effort_reserve"), "must be below 1 (a share of the limit)");
    }
    for (const char* key : {"goal_bias", "connect_bias"}) {
      if (!node[key]) continue;
      const double value = in.non_negative(node[key], sub_field(f, key));
      if (value > 1.0) in.fail(node[key], sub_field(f, key), "is a probability, at most 1");
      (std::string(key) == "goal_bias" ? s.goal_bias : s.connect_bias) = value;
    }
    if (s.goal_bias + s.connect_bias > 1.0)
      in.fail(node, f, "goal_bias + connect_bias must not exceed 1");
    if (node["integrator"]) {
      const std::string name = in.text(node["integrator"], sub_field(f, "integrator"));
      if (!parse_integration_method(name, s.integration.method) ||
          s.integration.method == IntegrationMethod::ambient_rk4)
        in.fail(node["integrator"], sub_field(f, "integrator"),
                fmt::format("unknown integrator '{}' (rk4, trapezoid or projected-rk4)", name));
    }
    if (node["step"]) {
      s.integration.step = in.positive(node["step"], sub_field(f, "step"));
      if (s.integration.step > 0.05) in.fail(node["step"], sub_field(f, "step"), "must be at most 0.05 s");
    }
    if (node["max_nodes"]) {
      s.max_nodes = in.integer(node["max_nodes"], sub_field(f, "max_nodes"));
      if (s.max_nodes < 2) in.fail(node["max_nodes"], sub_field(f, "max_nodes"), "must be at least 2");
    }
    if (node["time_limit"]) s.time_limit = in.positive(node["time_limit"], sub_field(f, "time_limit"));
    if (node["seed"]) s.seed = static_cast<std::uint64_t>(in.integer(node["seed"], sub_field(f, "seed")));
  }

  if (const YAML::Node node = root["atlas"]) {
    const std::string f = "atlas";
    in.require_map(node, f);
    in.allow_only(node, {"chart_radius", "sampling_radius", "chart_error", "chart_angle", "max_charts"}, f);
    AtlasSettings& a = p.atlas;
    if (node["chart_radius"]) a.chart_radius = in.positive(node["chart_radius"], sub_field(f, "chart_radius"));
    if (node["sampling_radius"]) a.sampling_radius = in.positive(node["sampling_radius"], sub_field(f, "sampling_radius"));
    if (node["chart_error"]) a.chart_error = in.positive(node["chart_error"], sub_field(f, "chart_error"));
    if (node["chart_angle"]) a.chart_angle = in.positive(node["chart_angle"], sub_field(f, "chart_angle"));
    if (node["max_charts"]) {
      a.max_charts = in.integer(node["max_charts"], sub_field(f, "max_charts"));
      if (a.max_charts < 2) in.fail(node["max_charts"], sub_field(f, "max_charts"), "must be at least 2");
    }
  }

  StateFields start = read_state(in, root, "start", p.model);
  StateFields goal = read_state(in, root, "goal", p.model);
  p.start_q = start.q;
  p.start_v = start.v;
  p.goal_q = goal.q;
  p.goal_v = goal.v;
  check_state(p, p.start_q, p.start_v, "start", start.line, project);
  check_state(p, p.goal_q, p.goal_v, "goal", goal.line, project);
  return p;
}

Problem planning_problem(const Problem& problem) {
  Problem planning = problem;
  for (int a : planning.model.actuated)
    planning.model.joints[a].effort_limit *= 1.0 - problem.planner.effort_reserve;
  return planning;
}

}  // namespace kinoatlas
