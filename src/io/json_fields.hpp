#pragma once
// Typed access to JSON fields with errors that name the file and field, as
// YamlFields does for YAML. Internal to the library's file readers.

#include <kinoatlas/planning/plan_result.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace kinoatlas::detail {

class JsonFields {
 public:
  explicit JsonFields(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& problem) const;

  // The entry `key` of object `obj`, of the named kind; fails when it is
  // missing or of another kind (numbers must also be finite).
  double number(const nlohmann::json& obj, const std::string& key, const std::string& field) const;
  int integer(const nlohmann::json& obj, const std::string& key, const std::string& field) const;
  std::uint64_t unsigned_integer(const nlohmann::json& obj, const std::string& key, const std::string& field) const;
  bool boolean(const nlohmann::json& obj, const std::string& key, const std::string& field) const;
  std::string text(const nlohmann::json& obj, const std::string& key, const std::string& field) const;
  std::vector<std::string> names(const nlohmann::json& obj, const std::string& key, const std::string& field) const;
  const nlohmann::json& array(const nlohmann::json& obj, const std::string& key, const std::string& field) const;
  VecX vector(const nlohmann::json& obj, const std::string& key, const std::string& field, std::size_t size) const;
  VecX vector(const nlohmann::json& obj, const std::string& key, const std::string& field) const;  // any length

 private:
  const nlohmann::json& entry(const nlohmann::json& obj, const std::string& key, const std::string& field) const;
  std::string file_;
};

// A plan's statistics, the "stats" object of trajectory and benchmark files,
// and back (`field` names the object in errors; missing entries are zero).
nlohmann::json stats_json(const PlannerStats& stats);
PlannerStats read_stats_json(const JsonFields& in, const nlohmann::json& stats, const std::string& field);

// Parses JSON; a syntax error, a number beyond double, text that is not
// UTF-8 or a duplicate key becomes InputError.
nlohmann::json parse_json_text(const std::string& text, const std::string& name);
// The same, handing each element of the top-level array `streamed` to
// `element` as soon as it is parsed and keeping an empty array in its
// place: a file of a million samples never stands whole in memory as a
// document. Whatever `element` throws ends the parse.
using ElementReader = std::function<void(const nlohmann::json&)>;
nlohmann::json parse_json_text(const std::string& text, const std::string& name, std::string_view streamed,
                               const ElementReader& element);

}  // namespace kinoatlas::detail
