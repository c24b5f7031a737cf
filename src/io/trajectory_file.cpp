#include <kinoatlas/core/error.hpp>
#include <kinoatlas/core/output_file.hpp>
#include <kinoatlas/io/trajectory_file.hpp>

#include "csv_field.hpp"
#include "json_fields.hpp"
#include "core/input_text.hpp"

#include <fmt/format.h>

#include <cmath>
#include <sstream>
#include <tuple>
#include <utility>
#include <vector>

namespace kinoatlas {

namespace {

using nlohmann::json;

json to_list(const VecX& x) { return std::vector<double>(x.data(), x.data() + x.size()); }

// The motion: format, names, samples and the junction (when `with_junction`,
// null without one, as plans write it).
json motion_json(const Trajectory& t, bool success, bool with_junction) {
  json doc;
  doc["format"] = kTrajectoryFormat;
  doc["success"] = success;
  doc["model"] = t.model;
  doc["coordinates"] = t.coordinates;
  doc["actuated"] = t.actuated;
  json samples = json::array();
  for (const Sample& s : t.samples) {
    json js = {{"t", s.t}, {"q", to_list(s.q)}, {"v", to_list(s.v)}, {"u", to_list(s.u)}};
    if (s.b) js["b"] = *s.b;
    samples.push_back(std::move(js));
  }
  doc["samples"] = std::move(samples);
  if (with_junction) {
    doc["junction"] = nullptr;
    if (const auto& j = t.junction) {
      doc["junction"] = {{"index", j->index}, {"gap", j->gap}};
      if (j->gap_before) doc["junction"]["gap_before"] = *j->gap_before;
    }
  }
  return doc;
}

json gap_closing_json(const GapClosingResult& r) {
  json j = {{"closed", r.closed},
            {"gap_before", r.gap_before},
            {"gap_after", r.gap_after},
            {"segments", r.segments},
            {"iterations", r.iterations},
            {"time_s", r.time_s},
            {"rejected_meetings", r.rejected_meetings},
            {"skipped_meetings", r.skipped_meetings},
            {"rejected_time_s", r.rejected_time_s},
            {"goal_region", r.goal_region}};
  if (!r.message.empty()) j["message"] = r.message;
  return j;
}

json tracking_report_json(const TrackingReport& r) {
  return {{"steps", r.steps},
          {"saturated_steps", r.saturated_steps},
          {"saturated_fraction", r.steps > 0 ? static_cast<double>(r.saturated_steps) / r.steps : 0.0},
          {"max_error", r.max_error},
          {"rms_error", r.rms_error},
          {"final_error", r.final_error},
          {"max_full_error", r.max_full_error},
          {"max_end_effector_error", r.max_end_effector_error},
          {"max_velocity_error", r.max_velocity_error},
          {"max_effort_ratio", r.max_effort_ratio},
          {"max_loop_residual", r.max_loop_residual},
          {"min_abs_det", r.min_abs_det},
          {"estimator_failed", r.estimator_failed},
          {"engine_failed", r.engine_failed}};
}

// Text that is not valid UTF-8 (a name from a file) is replaced, not thrown on.
std::string text_of(const json& doc) { return doc.dump(1, ' ', false, json::error_handler_t::replace) + '\n'; }

}  // namespace

std::string plan_json(const PlanResult& r) {
  json doc = motion_json(r.trajectory, r.solved(), true);
  if (r.goal_error) doc["goal_error"] = *r.goal_error;
  if (!r.message.empty()) doc["message"] = r.message;
  if (r.gap_closing) doc["gap_closing"] = gap_closing_json(*r.gap_closing);
  doc["planner"] = to_string(r.planner);
  doc["singularity_avoidance"] = r.singularity_avoidance;
  doc["stats"] = detail::stats_json(r.stats);
  return text_of(doc);
}

std::string simulation_json(const SimulationResult& r) {
  json doc = motion_json(r.trajectory, r.completed, false);
  if (!r.message.empty()) doc["message"] = r.message;
  doc["singularity_avoidance"] = r.singularity_avoidance;
  doc["integrator"] = to_string(r.method);
  doc["charts"] = r.charts;
  return text_of(doc);
}

std::string tracking_json(const TrackingResult& r) {
  json doc = motion_json(r.executed, r.completed(), false);
  doc["engine"] = r.engine;
  doc["tracking"] = tracking_report_json(r.report);
  if (!r.report.message.empty()) doc["message"] = r.report.message;
  return text_of(doc);
}

std::string optimization_json(const OptimizeResult& r) {
  json doc = motion_json(r.trajectory, r.succeeded(), true);
  if (!r.message.empty()) doc["message"] = r.message;
  json rounds = json::array();
  for (const OptimizeRound& o : r.history)
    rounds.push_back({{"intervals", o.intervals},
                      {"iterations", o.iterations},
                      {"duration", o.duration},
                      {"max_resimulation_q", o.max_resimulation_q},
                      {"max_resimulation_v", o.max_resimulation_v},
                      {"velocity_share", o.velocity_share},
                      {"passed", o.passed}});
  doc["optimization"] = {{"objective", to_string(r.objective)},
                         {"status", to_string(r.status)},
                         {"intervals", r.intervals},
                         {"rounds", std::move(rounds)},
                         {"iterations", r.iterations},
                         {"objective_before", r.objective_before},
                         {"objective_after", r.objective_after},
                         {"duration_before", r.duration_before},
                         {"duration_after", r.duration_after},
                         {"effort_before", r.effort_before},
                         {"effort_after", r.effort_after},
                         {"solve_time_s", r.solve_time_s},
                         {"derivative_time_s", r.derivative_time_s},
                         {"constraint_violation", r.constraint_violation}};
  return text_of(doc);
}

void write_optimization(const OptimizeResult& r, const std::string& path) {
  write_file_atomically(path, optimization_json(r));
}

void write_plan(const PlanResult& r, const std::string& path) { write_file_atomically(path, plan_json(r)); }
void write_simulation(const SimulationResult& r, const std::string& path) {
  write_file_atomically(path, simulation_json(r));
}
void write_tracking(const TrackingResult& r, const std::string& path) { write_file_atomically(path, tracking_json(r)); }

std::string trajectory_csv(const Trajectory& trajectory) {
  std::ostringstream out;
  const bool has_b = !trajectory.samples.empty() && trajectory.samples.front().b.has_value();
  out << "t";
  for (const auto& c : trajectory.coordinates) out << "," << detail::csv_field(c);
  for (const auto& c : trajectory.coordinates) out << "," << detail::csv_field("d" + c);
  for (const auto& c : trajectory.actuated) out << "," << detail::csv_field("u_" + c);
  if (has_b) out << ",b";
  out << '\n';
  for (const Sample& s : trajectory.samples) {
    out << fmt::format("{:.17g}", s.t);
    for (double x : s.q) out << fmt::format(",{:.17g}", x);
    for (double x : s.v) out << fmt::format(",{:.17g}", x);
    for (double x : s.u) out << fmt::format(",{:.17g}", x);
    if (has_b) out << fmt::format(",{:.17g}", s.b.value_or(0.0));
    out << '\n';
  }
  return out.str();
}

void write_trajectory_csv(const Trajectory& trajectory, const std::string& path) {
  write_file_atomically(path, trajectory_csv(trajectory));
}

namespace {

// Reads a trajectory document in stages; every field's type is checked.
// The samples are read one by one as the parser reaches them (the
// document never holds them all), so their lengths are checked once the
// names, which may come later in the file, are known.
class TrajectoryReader {
 public:
  TrajectoryReader(const std::string& source, const std::function<void()>& poll)
      : source_(source), in_(source), poll_(poll) {}

  TrajectoryFile read(const std::string& text) {
    const json doc = detail::parse_json_text(text, source_, "samples", [this](const json& js) { read_sample(js); });
    if (!doc.is_object() || !doc.contains("format") || doc["format"] != kTrajectoryFormat)
      in_.fail("format", fmt::format("not a {} file", kTrajectoryFormat));
    TrajectoryFile file;
    Trajectory& t = file.trajectory;
    t.source = source_;
    file.success = in_.boolean(doc, "success", "success");
    t.model = in_.text(doc, "model", "model");
    t.coordinates = in_.names(doc, "coordinates", "coordinates");
    t.actuated = in_.names(doc, "actuated", "actuated");
    in_.array(doc, "samples", "samples");
    check_lengths(t.coordinates.size(), t.actuated.size());
    t.samples = std::move(samples_);
    read_junction(doc, t);
    if (doc.contains("message") && !doc["message"].is_null()) file.message = in_.text(doc, "message", "message");
    if (doc.contains("stats") && doc["stats"].is_object())
      file.stats = detail::read_stats_json(in_, doc["stats"], "stats");
    return file;
  }

 private:
  void read_sample(const json& js);
  void check_lengths(std::size_t nq, std::size_t na) const;
  void read_junction(const json& doc, Trajectory& t) const;

  std::string source_;
  detail::JsonFields in_;
  const std::function<void()>& poll_;
  std::vector<Sample> samples_;
};

// Between polls: a fraction of a millisecond of reading.
constexpr std::size_t kSamplesPerPoll = 1000;

void TrajectoryReader::read_sample(const json& js) {
  const std::size_t i = samples_.size();
  if (poll_ && i % kSamplesPerPoll == 0) poll_();
  const std::string field = fmt::format("samples[{}]", i);
  if (!js.is_object()) in_.fail(field, "expected an object with t, q, v, u");
  Sample s;
  s.t = in_.number(js, "t", field + ".t");
  s.q = in_.vector(js, "q", field + ".q");
  s.v = in_.vector(js, "v", field + ".v");
  s.u = in_.vector(js, "u", field + ".u");
  if (js.contains("b")) s.b = in_.number(js, "b", field + ".b");
  if (s.t < 0.0 || s.t > kMaxTrajectoryTime)
    in_.fail(field + ".t", fmt::format("must be in [0, {:g}] s", kMaxTrajectoryTime));
  for (const auto& [values, key] : {std::pair{&s.q, ".q"}, std::pair{&s.v, ".v"}, std::pair{&s.u, ".u"}})
    if (!(values->array().abs() <= kMaxTrajectoryValue).all())
      in_.fail(field + key, fmt::format("values must be within +-{:g}", kMaxTrajectoryValue));
  if (s.b && std::abs(*s.b) > kMaxTrajectoryValue)
    in_.fail(field + ".b", fmt::format("must be within +-{:g}", kMaxTrajectoryValue));
  if (!samples_.empty() && s.t < samples_.back().t) in_.fail(field + ".t", "times must not decrease");
  samples_.push_back(std::move(s));
}

void TrajectoryReader::check_lengths(std::size_t nq, std::size_t na) const {
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const Sample& s = samples_[i];
    for (const auto& [values, key, size] :
         {std::tuple{&s.q, ".q", nq}, std::tuple{&s.v, ".v", nq}, std::tuple{&s.u, ".u", na}})
      if (static_cast<std::size_t>(values->size()) != size)
        in_.fail(fmt::format("samples[{}]{}", i, key), fmt::format("expected a list of {} numbers", size));
  }
}

void TrajectoryReader::read_junction(const json& doc, Trajectory& t) const {
  if (!doc.contains("junction") || doc["junction"].is_null()) return;
  const json& j = doc["junction"];
  if (!j.is_object()) in_.fail("junction", "expected an object with index and gap, or null");
  Junction junction;
  junction.index = in_.integer(j, "index", "junction.index");
  junction.gap = in_.number(j, "gap", "junction.gap");
  if (j.contains("gap_before")) junction.gap_before = in_.number(j, "gap_before", "junction.gap_before");
  if (junction.index < 0 || junction.index + 1 >= static_cast<int>(t.samples.size()))
    in_.fail("junction.index", "outside the samples");
  t.junction = junction;
}

}  // namespace

TrajectoryFile parse_trajectory_file(const std::string& text, const std::string& name,
                                     const std::function<void()>& poll) {
  return TrajectoryReader(name, poll).read(text);
}

TrajectoryFile read_trajectory_file(const std::string& path, const std::function<void()>& poll) {
  return parse_trajectory_file(detail::read_input_file(path), path, poll);
}

}  // namespace kinoatlas
