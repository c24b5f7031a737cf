#include <kinoatlas/core/error.hpp>
#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/model/closure_rows.hpp>
#include <kinoatlas/model/model_io.hpp>
#include <kinoatlas/model/task_space_state.hpp>
#include <kinoatlas/planning/problem_io.hpp>

#include "core/yaml_fields.hpp"
#include "model/shape_io.hpp"
#include "problem_validation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace kinoatlas {

namespace {

using detail::sub_field;

// Reads a problem document in named stages, like ModelReader: the fields'
// types here, their ranges in validate_problem (with the lines recorded).
class ProblemReader {
 public:
  ProblemReader(YAML::Node root, std::string source, std::filesystem::path base)
      : root_(std::move(root)), in_(source), base_(std::move(base)) {
    p_.source = std::move(source);
  }

  Problem read() {
    in_.require_map(root_, "");
    in_.allow_only(root_,
                   {"model", "start", "goal", "goal_tolerance", "project_states", "singularity_avoidance", "planner",
                    "atlas", "obstacles", "collisions"},
                   "");
    read_model();
    read_avoidance();
    read_planner();
    read_atlas();
    read_obstacles();
    read_collisions();
    read_states();
    detail::validate_problem(p_, lines_);
    return std::move(p_);
  }

 private:
  // The entry `key` of `map` (undefined when absent); records its line as `field`.
  YAML::Node get(const YAML::Node& map, const std::string& key, const std::string& field) {
    YAML::Node node = map[key];
    if (node) lines_[field] = node.Mark().line + 1;
    return node;
  }
  // The section `key` (undefined when absent), checked to hold only `known` keys.
  YAML::Node section(const std::string& key, const std::vector<std::string>& known) {
    YAML::Node node = get(root_, key, key);
    if (node) {
      in_.require_map(node, key);
      in_.allow_only(node, known, key);
    }
    return node;
  }

  void read_model();
  void read_avoidance();
  void read_planner();
  void read_planner_choices(const YAML::Node& node);
  void read_atlas();
  void read_obstacles();
  void read_collisions();
  std::vector<NamePair> read_pairs(const YAML::Node& node, const std::string& field);
  void read_states();
  void read_state(const std::string& key, VecX& q, VecX& v, bool project);
  void choose_closure_rows(const VecX& q, int line);
  void read_task_space_state(const YAML::Node& node, const std::string& key, VecX& q, VecX& v);
  Mat3 read_orientation(const YAML::Node& node, const std::string& field);
  VecX angles(const YAML::Node& node, const std::string& field);
  void require_reachable_mode(const YAML::Node& node, const std::string& key, const VecX& q);

  YAML::Node root_;
  detail::YamlFields in_;
  std::filesystem::path base_;
  detail::FieldLines lines_;
  Problem p_;
};

void ProblemReader::read_model() {
  const YAML::Node node = in_.require(root_, "model", "");
  const std::filesystem::path path = base_ / in_.text(node, "model");
  std::error_code ec;  // a name the system refuses (too long) is reported, not thrown
  if (!std::filesystem::is_regular_file(path, ec))
    in_.fail(node, "model",
             fmt::format("model file '{}' not found{}", path.string(), ec ? " (" + ec.message() + ")" : ""));
  p_.model = load_model(path.lexically_normal().string());
}

void ProblemReader::read_avoidance() {
  const std::string f = "singularity_avoidance";
  const YAML::Node node = section(f, {"enabled", "margin"});
  if (!node) return;
  if (auto n = get(node, "enabled", sub_field(f, "enabled")))
    p_.avoidance.enabled = in_.boolean(n, sub_field(f, "enabled"));
  if (auto n = get(node, "margin", sub_field(f, "margin")))
    p_.avoidance.margin = in_.positive(n, sub_field(f, "margin"));
}

void ProblemReader::read_planner() {
  const std::string f = "planner";
  const YAML::Node node =
      section(f, {"bidirectional", "action_time", "actions_per_extension", "simulated_actions", "always_extend",
                  "steering", "effort_reserve", "goal_bias", "connect_bias", "integrator", "step", "max_nodes",
                  "time_limit", "seed", "close_gap", "threads", "optimize"});
  if (!node) return;
  PlannerSettings& s = p_.planner;
  auto field = [&](const char* key) { return get(node, key, sub_field(f, key)); };
  if (auto n = field("bidirectional")) s.bidirectional = in_.boolean(n, sub_field(f, "bidirectional"));
  if (auto n = field("close_gap")) s.close_gap = in_.boolean(n, sub_field(f, "close_gap"));
  if (auto n = field("action_time")) s.action_time = in_.positive(n, sub_field(f, "action_time"));
  if (auto n = field("actions_per_extension"))
    s.actions_per_extension = in_.integer(n, sub_field(f, "actions_per_extension"));
  if (auto n = field("simulated_actions")) s.simulated_actions = in_.integer(n, sub_field(f, "simulated_actions"));
  if (auto n = field("always_extend")) s.always_extend = in_.boolean(n, sub_field(f, "always_extend"));
  if (auto n = field("effort_reserve")) s.effort_reserve = in_.non_negative(n, sub_field(f, "effort_reserve"));
  if (auto n = field("goal_bias")) s.goal_bias = in_.non_negative(n, sub_field(f, "goal_bias"));
  if (auto n = field("connect_bias")) s.connect_bias = in_.non_negative(n, sub_field(f, "connect_bias"));
  if (auto n = field("step")) s.integration.step = in_.positive(n, sub_field(f, "step"));
  if (auto n = field("max_nodes")) s.max_nodes = in_.integer(n, sub_field(f, "max_nodes"));
  if (auto n = field("time_limit")) s.time_limit = in_.positive(n, sub_field(f, "time_limit"));
  if (auto n = field("threads")) s.threads = in_.integer(n, sub_field(f, "threads"));
  if (auto n = field("seed")) {
    const int seed = in_.integer(n, sub_field(f, "seed"));
    if (seed < 0) in_.fail(n, sub_field(f, "seed"), "must not be negative");
    s.seed = static_cast<std::uint64_t>(seed);
  }
  read_planner_choices(node);
}

// The fields that name one of a few choices.
void ProblemReader::read_planner_choices(const YAML::Node& node) {
  PlannerSettings& s = p_.planner;
  if (auto n = get(node, "steering", "planner.steering")) {
    const std::string name = in_.text(n, "planner.steering");
    if (name == "linearised")
      s.steering = Steering::linearised;
    else if (name == "random")
      s.steering = Steering::random;
    else
      in_.fail(n, "planner.steering", fmt::format("unknown steering '{}' (linearised or random)", name));
  }
  if (auto n = get(node, "integrator", "planner.integrator")) {
    const std::string name = in_.text(n, "planner.integrator");
    if (!parse_integration_method(name, s.integration.method) || s.integration.method == IntegrationMethod::ambient_rk4)
      in_.fail(n, "planner.integrator", fmt::format("unknown integrator '{}' (rk4, trapezoid or projected-rk4)", name));
  }
  if (auto n = get(node, "optimize", "planner.optimize")) {
    const std::string name = in_.text(n, "planner.optimize");
    Objective objective;
    if (!parse_objective(name, objective))
      in_.fail(n, "planner.optimize", fmt::format("unknown objective '{}' (time or effort)", name));
    s.optimize = objective;
  }
}

void ProblemReader::read_atlas() {
  const std::string f = "atlas";
  const YAML::Node node = section(f, {"chart_radius", "sampling_radius", "chart_error", "chart_angle", "max_charts"});
  if (!node) return;
  AtlasSettings& a = p_.atlas;
  auto field = [&](const char* key) { return get(node, key, sub_field(f, key)); };
  if (auto n = field("chart_radius")) a.chart_radius = in_.positive(n, sub_field(f, "chart_radius"));
  if (auto n = field("sampling_radius")) a.sampling_radius = in_.positive(n, sub_field(f, "sampling_radius"));
  if (auto n = field("chart_error")) a.chart_error = in_.positive(n, sub_field(f, "chart_error"));
  if (auto n = field("chart_angle")) a.chart_angle = in_.positive(n, sub_field(f, "chart_angle"));
  if (auto n = field("max_charts")) a.max_charts = in_.integer(n, sub_field(f, "max_charts"));
}

void ProblemReader::read_obstacles() {
  const YAML::Node list = get(root_, "obstacles", "obstacles");
  if (!list) return;
  in_.require_sequence(list, "obstacles");
  const detail::PointReader at = [&](const YAML::Node& n, const std::string& f) {
    return detail::read_vec3(in_, n, f);
  };
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string f = detail::index_field("obstacles", i);
    in_.require_map(list[i], f);
    Obstacle o;
    o.name = in_.text(in_.require(list[i], "name", f), sub_field(f, "name"));
    lines_[sub_field(f, "name")] = list[i]["name"].Mark().line + 1;
    o.shape = detail::read_shape(in_, list[i], f, at, {"name"});
    p_.obstacles.push_back(std::move(o));
  }
}

void ProblemReader::read_collisions() {
  const std::string f = "collisions";
  const YAML::Node node = section(f, {"clearance", "check", "ignore"});
  if (!node) return;
  CollisionSettings& c = p_.collisions;
  if (auto n = get(node, "clearance", sub_field(f, "clearance")))
    c.clearance = in_.non_negative(n, sub_field(f, "clearance"));
  if (auto n = get(node, "check", sub_field(f, "check"))) {
    if (!(n.IsScalar() && n.Scalar() == "all")) c.check = read_pairs(n, sub_field(f, "check"));
  }
  if (auto n = get(node, "ignore", sub_field(f, "ignore"))) c.ignore = read_pairs(n, sub_field(f, "ignore"));
}

// A list of [NAME, NAME] pairs; each pair's line recorded for validate_problem.
std::vector<NamePair> ProblemReader::read_pairs(const YAML::Node& node, const std::string& field) {
  if (!node.IsSequence()) in_.fail(node, field, "expected 'all' or a list of [NAME, NAME] pairs");
  std::vector<NamePair> pairs;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string f = detail::index_field(field, i);
    if (!node[i].IsSequence() || node[i].size() != 2) in_.fail(node[i], f, "expected a pair [NAME, NAME]");
    lines_[f] = node[i].Mark().line + 1;
    pairs.push_back({in_.text(node[i][0], detail::index_field(f, 0)), in_.text(node[i][1], detail::index_field(f, 1))});
  }
  return pairs;
}

// The two states and the tolerance around the goal.
void ProblemReader::read_states() {
  if (const YAML::Node t = get(root_, "goal_tolerance", "goal_tolerance"))
    p_.goal_tolerance = in_.positive(t, "goal_tolerance");
  const YAML::Node flag = get(root_, "project_states", "project_states");
  const bool project = flag && in_.boolean(flag, "project_states");
  read_state("start", p_.start_q, p_.start_v, project);
  read_state("goal", p_.goal_q, p_.goal_v, project);
}

// A spatial model keeps the closure rows independent at the start
// (select_closure_rows); then it must have a motor per freedom.
void ProblemReader::choose_closure_rows(const VecX& q, int line) {
  if (!q.allFinite()) return;  // accept_state names the field
  const ClosureRank rank = select_closure_rows(p_.model, q);
  if (p_.model.na() != p_.model.dof())
    throw InputError(p_.source, line, "start.q",
                     fmt::format("at this state the loops of model '{}' keep {} of their {} "
                                 "closure rows: {} degree(s) of freedom for {} actuated joint(s)",
                                 p_.model.name, rank.kept, rank.rows, p_.model.dof(), p_.model.na()));
}

// A state given by its end effector's pose and velocity (docs/PROBLEM_FORMAT.md,
// "States in task space"); `q`, when given, is Newton's starting guess
// (else q = 0, moved into every coordinate's position limits).
void ProblemReader::read_task_space_state(const YAML::Node& node, const std::string& key, VecX& q, VecX& v) {
  const std::string field = key + ".end_effector";
  const YAML::Node ee = node["end_effector"];
  in_.require_map(ee, field);
  in_.allow_only(ee, {"position", "velocity", "orientation", "angular_velocity"}, field);
  if (node["v"])
    in_.fail(node["v"], key + ".v", "give the velocity as end_effector.velocity, or v without end_effector");
  const Model& model = p_.model;
  const int dims = model.spatial ? 3 : 2;
  const YAML::Node position_node = in_.require(ee, "position", field);
  EndEffectorTarget target;
  target.position = in_.vector(position_node, field + ".position", dims);
  target.velocity = ee["velocity"] ? in_.vector(ee["velocity"], field + ".velocity", dims) : VecX::Zero(dims);
  if (ee["orientation"]) target.orientation = read_orientation(ee["orientation"], field + ".orientation");
  if (ee["angular_velocity"]) {
    if (!target.orientation)
      in_.fail(ee["angular_velocity"], field + ".angular_velocity", "give the orientation with the angular velocity");
    target.angular_velocity = angles(ee["angular_velocity"], field + ".angular_velocity");
  }
  VecX guess = node["q"] ? in_.vector(node["q"], key + ".q", model.nq()) : VecX::Zero(model.nq());
  if (!node["q"])
    for (int i = 0; i < model.nq(); ++i)
      guess[i] = std::clamp(0.0, model.joints[i].lower.value_or(-INFINITY), model.joints[i].upper.value_or(INFINITY));
  const TaskSpaceState state = solve_task_space_state(model, target, guess);
  if (state.status != TaskSpaceStatus::solved) in_.fail(position_node, field + ".position", state.message);
  q = state.q;
  v = state.v;
}

// Roll, pitch and yaw in degrees, R = Rz(yaw) Ry(pitch) Rx(roll) (spatial),
// or one angle in degrees (planar).
Mat3 ProblemReader::read_orientation(const YAML::Node& node, const std::string& field) {
  const VecX degrees = angles(node, field);
  if (!(degrees.array().abs() <= 360.0).all()) in_.fail(node, field, "angles must be within +-360 degrees");
  const VecX r = degrees * (M_PI / 180.0);
  return p_.model.spatial ? roll_pitch_yaw_rotation(r[0], r[1], r[2]) : roll_pitch_yaw_rotation(0.0, 0.0, r[0]);
}

// Three numbers in space; one in the plane, alone or in a list.
VecX ProblemReader::angles(const YAML::Node& node, const std::string& field) {
  if (!p_.model.spatial && !node.IsSequence()) return VecX::Constant(1, in_.number(node, field));
  return in_.vector(node, field, p_.model.spatial ? 3 : 1);
}

// A goal pose solved on the other side of the forward singularity from the
// start (another assembly mode: no motion on the manifold joins them) is
// refused naming the pose. (Inside the margin, validate_problem names it.)
void ProblemReader::require_reachable_mode(const YAML::Node& node, const std::string& key, const VecX& q) {
  const std::string field = key + ".end_effector";
  const int line = node["end_effector"].Mark().line + 1;
  if (key == "start" || !p_.avoidance.enabled) return;
  DynamicsData data(p_.model);
  const double here = singularity_function(p_.model, q, data), start = singularity_function(p_.model, p_.start_q, data);
  if ((here > 0) != (start > 0))
    throw InputError(p_.source, line, field,
                     fmt::format("across the forward singularity from the start (det(Phi_r) = {:+.4g} here, {:+.4g} "
                                 "at the start): no singularity-free motion joins them; give {}.q as Newton's "
                                 "guess on the start's side",
                                 here, start, key));
}

// Reads a state and moves it onto the manifold (accept_state: silently
// within kStateTolerance, further only with project_states).
void ProblemReader::read_state(const std::string& key, VecX& q, VecX& v, bool project) {
  const YAML::Node node = in_.require(root_, key, "");
  in_.require_map(node, key);
  in_.allow_only(node, {"q", "v", "end_effector"}, key);
  const int line = node.Mark().line + 1;
  lines_[key + ".q"] = lines_[key + ".v"] = line;
  const int nq = p_.model.nq();
  if (node["end_effector"]) {
    read_task_space_state(node, key, q, v);
  } else {
    q = in_.vector(in_.require(node, "q", key), key + ".q", nq);
    v = node["v"] ? in_.vector(node["v"], key + ".v", nq) : VecX::Zero(nq);
  }
  if (key == "start" && p_.model.spatial) choose_closure_rows(q, line);
  // A state given in task space is named by its end_effector field, here
  // and in validate_problem.
  if (node["end_effector"]) {
    const std::string field = key + ".end_effector";
    lines_[field] = node["end_effector"].Mark().line + 1;
    accept_state(p_.model, q, v, {p_.source, lines_[field], field, field}, project);
    require_reachable_mode(node, key, q);
  } else {
    accept_state(p_.model, q, v, {p_.source, line, key + ".q", key + ".v"}, project);
  }
}

}  // namespace

Problem load_problem(const std::string& path) {
  return ProblemReader(detail::parse_yaml_file(path), path, std::filesystem::path(path).parent_path()).read();
}

Problem parse_problem(const std::string& yaml_text, const std::string& name, const std::string& base_directory) {
  return ProblemReader(detail::parse_yaml_text(yaml_text, name), name, base_directory).read();
}

}  // namespace kinoatlas
