#pragma once
// Typed access to YAML fields with errors that name the file, line and field.
// Internal to the library: model and problem loaders share it.

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/core/types.hpp>

#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>
#include <vector>

namespace kinoatlas::detail {

// Every number of a model or problem file is within +-kMaxNumber, and every
// positive one (a limit, a time, a tolerance) at least kMinPositive: so that
// no product or ratio of them overflows. Fields with narrower ranges check
// them on top (docs/MODEL_FORMAT.md, docs/PROBLEM_FORMAT.md).
inline constexpr double kMaxNumber = 1e6;
inline constexpr double kMinPositive = 1e-6;

class YamlFields {
 public:
  explicit YamlFields(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& field, const std::string& problem) const;

  // The entry `key` of map `node`; fails when it is missing.
  YAML::Node require(const YAML::Node& node, const std::string& key, const std::string& field) const;
  void require_map(const YAML::Node& node, const std::string& field) const;
  void require_sequence(const YAML::Node& node, const std::string& field) const;
  // Fails on keys not in `known`: a misspelt optional field should not be
  // silently ignored.
  void allow_only(const YAML::Node& map, const std::vector<std::string>& known, const std::string& field) const;

  double number(const YAML::Node& node, const std::string& field) const;
  double positive(const YAML::Node& node, const std::string& field) const;
  double non_negative(const YAML::Node& node, const std::string& field) const;
  std::string text(const YAML::Node& node, const std::string& field) const;
  bool boolean(const YAML::Node& node, const std::string& field) const;
  int integer(const YAML::Node& node, const std::string& field) const;
  Vec2 vec2(const YAML::Node& node, const std::string& field) const;
  VecX vector(const YAML::Node& node, const std::string& field, int expected_size) const;

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

inline std::string index_field(const std::string& base, std::size_t i) { return base + "[" + std::to_string(i) + "]"; }
inline std::string sub_field(const std::string& base, const std::string& key) {
  return base.empty() ? key : base + "." + key;
}

// Parses a whole file (or text) and turns a YAML syntax error into InputError.
YAML::Node parse_yaml_file(const std::string& path);
YAML::Node parse_yaml_text(const std::string& text, const std::string& name);

}  // namespace kinoatlas::detail
