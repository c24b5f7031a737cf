#include <kinoatlas/core/error.hpp>
#include <kinoatlas/core/output_file.hpp>
#include <kinoatlas/io/set_points_file.hpp>

#include "csv_field.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <sstream>

namespace kinoatlas {

namespace {

using nlohmann::json;

// Whole seconds and nanoseconds, as ROS's duration holds a time.
struct RosDuration {
  long long secs = 0, nsecs = 0;
};

RosDuration ros_duration(double t) {
  double secs = std::floor(t);
  double nsecs = std::round((t - secs) * 1e9);
  if (nsecs >= 1e9) {
    secs += 1;
    nsecs -= 1e9;
  }
  return {static_cast<long long>(secs), static_cast<long long>(nsecs)};
}

json duration_json(double t) {
  const RosDuration d = ros_duration(t);
  return {{"secs", d.secs}, {"nsecs", d.nsecs}};
}

json row_json(const MatX& m, int k) {
  json row = json::array();
  for (Eigen::Index a = 0; a < m.cols(); ++a) row.push_back(m(k, a));
  return row;
}

json joint_trajectory(const SetPoints& p) {
  json points = json::array();
  for (int k = 0; k < p.size(); ++k)
    points.push_back({{"positions", row_json(p.position, k)},
                      {"velocities", row_json(p.velocity, k)},
                      {"accelerations", row_json(p.acceleration, k)},
                      {"effort", row_json(p.effort, k)},
                      {"time_from_start", duration_json(p.t[k])}});
  return {{"header", {{"seq", 0}, {"stamp", {{"secs", 0}, {"nsecs", 0}}}, {"frame_id", ""}}},
          {"joint_names", p.joints},
          {"points", std::move(points)}};
}

// The shortest text that reads back as x, with a point and a signed
// exponent: YAML 1.1 (PyYAML) takes "1e-05" or "2" for a string or an int.
std::string yaml_float(double x) {
  std::string s = fmt::format("{}", x);
  if (s.find('.') == std::string::npos) {
    const auto e = s.find('e');
    if (e == std::string::npos)
      s += ".0";
    else
      s.insert(e, ".0");
  }
  return s;
}

void emit_row(YAML::Emitter& out, const MatX& m, int k) {
  out << YAML::Flow << YAML::BeginSeq;
  for (Eigen::Index a = 0; a < m.cols(); ++a) out << yaml_float(m(k, a));
  out << YAML::EndSeq;
}

void emit_point(YAML::Emitter& out, const SetPoints& p, int k) {
  const RosDuration time = ros_duration(p.t[k]);
  out << YAML::BeginMap;
  for (const auto& [key, m] : {std::pair{"positions", &p.position},
                               {"velocities", &p.velocity},
                               {"accelerations", &p.acceleration},
                               {"effort", &p.effort}}) {
    out << YAML::Key << key << YAML::Value;
    emit_row(out, *m, k);
  }
  out << YAML::Key << "time_from_start" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "secs"
      << YAML::Value << time.secs << YAML::Key << "nsecs" << YAML::Value << time.nsecs << YAML::EndMap << YAML::EndMap;
}

}  // namespace

SetPointsFormat parse_set_points_format(const std::string& name) {
  if (name == "csv") return SetPointsFormat::csv;
  if (name == "yaml") return SetPointsFormat::yaml;
  if (name == "json") return SetPointsFormat::json;
  throw InputError("", 0, "format", fmt::format("'{}' is not a format: csv, yaml or json", name));
}

SetPointsFormat set_points_format_of(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".csv") return SetPointsFormat::csv;
  if (ext == ".yaml" || ext == ".yml") return SetPointsFormat::yaml;
  if (ext == ".json") return SetPointsFormat::json;
  throw InputError("", 0, "out", "ends in neither .csv, .yaml, .yml nor .json: name the format");
}

SetPointsFormat set_points_format(const std::string& path, const std::string& name) {
  return name.empty() ? set_points_format_of(path) : parse_set_points_format(name);
}

std::string set_points_csv(const SetPoints& p) {
  std::ostringstream out;
  out << "t";
  for (const auto& j : p.joints)
    for (const char* column : {"position", "velocity", "acceleration", "effort"})
      out << ',' << detail::csv_field(fmt::format("{}_{}", j, column));
  out << '\n';
  for (int k = 0; k < p.size(); ++k) {
    out << fmt::format("{:.17g}", p.t[k]);
    for (Eigen::Index a = 0; a < p.position.cols(); ++a)
      out << fmt::format(",{:.17g},{:.17g},{:.17g},{:.17g}", p.position(k, a), p.velocity(k, a), p.acceleration(k, a),
                         p.effort(k, a));
    out << '\n';
  }
  return out.str();
}

std::string joint_trajectory_json(const SetPoints& p) { return joint_trajectory(p).dump(1) + "\n"; }

std::string joint_trajectory_yaml(const SetPoints& p) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "header" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "seq" << YAML::Value << 0
      << YAML::Key << "stamp" << YAML::Value << YAML::BeginMap << YAML::Key << "secs" << YAML::Value << 0 << YAML::Key
      << "nsecs" << YAML::Value << 0 << YAML::EndMap << YAML::Key << "frame_id" << YAML::Value << YAML::DoubleQuoted
      << "" << YAML::EndMap;
  out << YAML::Key << "joint_names" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const auto& j : p.joints) out << YAML::DoubleQuoted << j;
  out << YAML::EndSeq;
  out << YAML::Key << "points" << YAML::Value << YAML::BeginSeq;
  for (int k = 0; k < p.size(); ++k) emit_point(out, p, k);
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string set_points_text(const SetPoints& points, SetPointsFormat format) {
  switch (format) {
    case SetPointsFormat::csv:
      return set_points_csv(points);
    case SetPointsFormat::yaml:
      return joint_trajectory_yaml(points);
    case SetPointsFormat::json:
      break;
  }
  return joint_trajectory_json(points);
}

void write_set_points(const SetPoints& points, const std::string& path, SetPointsFormat format) {
  write_file_atomically(path, set_points_text(points, format));
}

}  // namespace kinoatlas
