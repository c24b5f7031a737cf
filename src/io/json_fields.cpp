#include <kinoatlas/core/error.hpp>

#include "json_fields.hpp"
#include "core/input_text.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <set>

namespace kinoatlas::detail {

using nlohmann::json;

void JsonFields::fail(const std::string& field, const std::string& problem) const {
  throw InputError(file_, 0, field, problem);
}

const json& JsonFields::entry(const json& obj, const std::string& key, const std::string& field) const {
  if (!obj.is_object()) fail(field, "expected an object around this field");
  const auto it = obj.find(key);
  if (it == obj.end()) fail(field, "missing required field");
  return *it;
}

double JsonFields::number(const json& obj, const std::string& key, const std::string& field) const {
  const json& j = entry(obj, key, field);
  if (!j.is_number()) fail(field, "expected a number");
  const double value = j.get<double>();
  if (!std::isfinite(value)) fail(field, "must be a finite number");
  return value;
}

int JsonFields::integer(const json& obj, const std::string& key, const std::string& field) const {
  const json& j = entry(obj, key, field);
  if (!j.is_number_integer()) fail(field, "expected an integer");
  const auto value = j.get<std::int64_t>();
  if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max())
    fail(field, "integer out of range");
  return static_cast<int>(value);
}

std::uint64_t JsonFields::unsigned_integer(const json& obj, const std::string& key, const std::string& field) const {
  const json& j = entry(obj, key, field);
  if (!j.is_number_unsigned()) fail(field, "expected a non-negative integer");
  return j.get<std::uint64_t>();
}

bool JsonFields::boolean(const json& obj, const std::string& key, const std::string& field) const {
  const json& j = entry(obj, key, field);
  if (!j.is_boolean()) fail(field, "expected true or false");
  return j.get<bool>();
}

std::string JsonFields::text(const json& obj, const std::string& key, const std::string& field) const {
  const json& j = entry(obj, key, field);
  if (!j.is_string()) fail(field, "expected a string");
  return j.get<std::string>();
}

std::vector<std::string> JsonFields::names(const json& obj, const std::string& key, const std::string& field) const {
  const json& j = array(obj, key, field);
  std::vector<std::string> out;
  for (const json& name : j) {
    if (!name.is_string()) fail(field, "expected a list of names");
    out.push_back(name.get<std::string>());
  }
  return out;
}

const json& JsonFields::array(const json& obj, const std::string& key, const std::string& field) const {
  const json& j = entry(obj, key, field);
  if (!j.is_array()) fail(field, "expected a list");
  return j;
}

VecX JsonFields::vector(const json& obj, const std::string& key, const std::string& field, std::size_t size) const {
  const json& j = array(obj, key, field);
  if (j.size() != size) fail(field, fmt::format("expected a list of {} numbers", size));
  VecX x(static_cast<Eigen::Index>(size));
  for (std::size_t i = 0; i < size; ++i) {
    if (!j[i].is_number()) fail(field, "expected numbers");
    x[static_cast<Eigen::Index>(i)] = j[i].get<double>();
    if (!std::isfinite(x[static_cast<Eigen::Index>(i)])) fail(field, "must be finite numbers");
  }
  return x;
}

json parse_json_text(const std::string& text, const std::string& name) {
  require_utf8(text, name);
  // nlohmann keeps the last of duplicate keys silently; the callback sees
  // every key and refuses a second one in the same object.
  std::vector<std::set<std::string>> keys;
  const json::parser_callback_t refuse_duplicates = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) keys.emplace_back();
    if (event == json::parse_event_t::object_end) keys.pop_back();
    if (event == json::parse_event_t::key && !keys.back().insert(parsed.get<std::string>()).second)
      throw InputError(name, 0, parsed.get<std::string>(), "duplicate key");
    return true;
  };
  try {
    return json::parse(text, refuse_duplicates);
  } catch (const json::exception& e) {
    throw InputError(name, 0, "(syntax)", e.what());
  }
}

}  // namespace kinoatlas::detail
