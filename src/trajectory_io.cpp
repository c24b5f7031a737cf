#include <kinoatlas/error.hpp>
#include <kinoatlas/trajectory.hpp>

#include <fmt/format.h>

#include <fstream>

namespace kinoatlas {

namespace {

nlohmann::json to_list(const VecX& x) { return std::vector<double>(x.data(), x.data() + x.size()); }

VecX from_list(const nlohmann::json& j, std::size_t size, const std::string& source,
               const std::string& field) {
  if (!j.is_array() || j.size() != size)
    throw InputError(source, 0, field, fmt::format("expected a list of {} numbers", size));
  VecX x(static_cast<Eigen::Index>(size));
  for (std::size_t i = 0; i < size; ++i) {
    if (!j[i].is_number()) throw InputError(source, 0, field, "expected numbers");
    x[static_cast<Eigen::Index>(i)] = j[i].get<double>();
  }
  return x;
}

std::ofstream open_for_writing(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path, 0, "", "cannot open file for writing");
  return out;
}

}  // namespace

Trajectory make_trajectory(const Model& model) {
  Trajectory t;
  t.model = model.name;
  t.coordinates = model.coordinate_names();
  t.actuated = model.actuated_names();
  return t;
}

nlohmann::json to_json(const Trajectory& trajectory) {
  nlohmann::json doc;
  doc["format"] = kTrajectoryFormat;
  doc["success"] = trajectory.success;
  doc["model"] = trajectory.model;
  doc["coordinates"] = trajectory.coordinates;
  doc["actuated"] = trajectory.actuated;
  nlohmann::json samples = nlohmann::json::array();
  for (const Sample& s : trajectory.samples) {
    nlohmann::json js = {{"t", s.t}, {"q", to_list(s.q)}, {"v", to_list(s.v)}, {"u", to_list(s.u)}};
    if (s.b) js["b"] = *s.b;
    samples.push_back(std::move(js));
  }
  doc["samples"] = std::move(samples);
  for (const auto& [key, value] : trajectory.extra.items()) doc[key] = value;
  return doc;
}

Trajectory trajectory_from_json(const nlohmann::json& doc, const std::string& source) {
  if (!doc.is_object() || doc.value("format", "") != kTrajectoryFormat)
    throw InputError(source, 0, "format", fmt::format("not a {} file", kTrajectoryFormat));
  Trajectory t;
  try {
    t.success = doc.at("success").get<bool>();
    t.model = doc.at("model").get<std::string>();
    t.coordinates = doc.at("coordinates").get<std::vector<std::string>>();
    t.actuated = doc.at("actuated").get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source, 0, "(header)", e.what());
  }
  const auto& samples = doc.find("samples");
  if (samples == doc.end() || !samples->is_array())
    throw InputError(source, 0, "samples", "expected a list of samples");
  for (std::size_t i = 0; i < samples->size(); ++i) {
    const auto& js = (*samples)[i];
    const std::string field = fmt::format("samples[{}]", i);
    if (!js.is_object() || !js.contains("t") || !js["t"].is_number())
      throw InputError(source, 0, field + ".t", "expected a time in seconds");
    Sample s;
    s.t = js["t"].get<double>();
    s.q = from_list(js.value("q", nlohmann::json()), t.coordinates.size(), source, field + ".q");
    s.v = from_list(js.value("v", nlohmann::json()), t.coordinates.size(), source, field + ".v");
    s.u = from_list(js.value("u", nlohmann::json()), t.actuated.size(), source, field + ".u");
    if (js.contains("b")) {
      if (!js["b"].is_number()) throw InputError(source, 0, field + ".b", "expected a number");
      s.b = js["b"].get<double>();
    }
    if (!t.samples.empty() && s.t < t.samples.back().t)
      throw InputError(source, 0, field + ".t", "times must not decrease");
    t.samples.push_back(std::move(s));
  }
  for (const auto& [key, value] : doc.items())
    if (key != "format" && key != "success" && key != "model" && key != "coordinates" &&
        key != "actuated" && key != "samples")
      t.extra[key] = value;
  return t;
}

void write_trajectory_json(const Trajectory& trajectory, const std::string& path) {
  std::ofstream out = open_for_writing(path);
  out << to_json(trajectory).dump(1) << '\n';
}

void write_trajectory_csv(const Trajectory& trajectory, const std::string& path) {
  std::ofstream out = open_for_writing(path);
  const bool has_b = !trajectory.samples.empty() && trajectory.samples.front().b.has_value();
  out << "t";
  for (const auto& c : trajectory.coordinates) out << "," << c;
  for (const auto& c : trajectory.coordinates) out << ",d" << c;
  for (const auto& c : trajectory.actuated) out << ",u_" << c;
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
}

Trajectory read_trajectory_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open file");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path, 0, "(syntax)", e.what());
  }
  return trajectory_from_json(doc, path);
}

}  // namespace kinoatlas
