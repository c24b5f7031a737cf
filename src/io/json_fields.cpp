#include <kinoatlas/core/error.hpp>
#include <kinoatlas/planning/problem.hpp>

#include "json_fields.hpp"
#include "core/input_text.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <optional>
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
  if (array(obj, key, field).size() != size) fail(field, fmt::format("expected a list of {} numbers", size));
  return vector(obj, key, field);
}

VecX JsonFields::vector(const json& obj, const std::string& key, const std::string& field) const {
  const json& j = array(obj, key, field);
  const std::size_t size = j.size();
  VecX x(static_cast<Eigen::Index>(size));
  for (std::size_t i = 0; i < size; ++i) {
    if (!j[i].is_number()) fail(field, "expected numbers");
    x[static_cast<Eigen::Index>(i)] = j[i].get<double>();
    if (!std::isfinite(x[static_cast<Eigen::Index>(i)])) fail(field, "must be finite numbers");
  }
  return x;
}

json stats_json(const PlannerStats& s) {
  json growth = json::array();
  for (const GrowthPoint& g : s.growth)
    growth.push_back({{"nodes", g.nodes},
                      {"iterations", g.iterations},
                      {"time_s", g.time_s},
                      {"nearest_time_s", g.nearest_time_s},
                      {"heap_bytes", g.heap_bytes}});
  return {{"planning_time_s", s.planning_time_s},
          {"cpu_time_s", s.cpu_time_s},
          {"nodes", s.nodes},
          {"start_tree_nodes", s.start_tree_nodes},
          {"goal_tree_nodes", s.goal_tree_nodes},
          {"charts", s.charts},
          {"iterations", s.iterations},
          {"goal_tree_extensions", s.goal_tree_extensions},
          {"seed", s.seed},
          {"threads", s.threads},
          {"search_seed", s.search_seed},
          {"best_gap", s.best_gap},
          {"repeated_motions", s.repeated_motions},
          {"nearest_time_s", s.nearest_time_s},
          {"heap_bytes", s.heap_bytes},
          {"growth", growth}};
}

PlannerStats read_stats_json(const JsonFields& in, const json& s, const std::string& field) {
  PlannerStats stats;
  // Times, counts and distances are never negative; heap_bytes is a
  // difference of the heap in use and may be.
  auto difference = [&](const json& obj, const char* key, const std::string& at) {
    return obj.contains(key) ? in.number(obj, key, at + "." + key) : 0.0;
  };
  auto number = [&](const json& obj, const char* key, const std::string& at) {
    const double value = difference(obj, key, at);
    if (value < 0.0) in.fail(at + "." + key, "must be at least 0");
    return value;
  };
  auto integer = [&](const json& obj, const char* key, const std::string& at) {
    const int value = obj.contains(key) ? in.integer(obj, key, at + "." + key) : 0;
    if (value < 0) in.fail(at + "." + key, "must be at least 0");
    return value;
  };
  stats.planning_time_s = number(s, "planning_time_s", field);
  stats.cpu_time_s = number(s, "cpu_time_s", field);
  stats.nodes = integer(s, "nodes", field);
  stats.start_tree_nodes = integer(s, "start_tree_nodes", field);
  stats.goal_tree_nodes = integer(s, "goal_tree_nodes", field);
  stats.charts = integer(s, "charts", field);
  stats.iterations = integer(s, "iterations", field);
  stats.goal_tree_extensions = integer(s, "goal_tree_extensions", field);
  if (s.contains("seed")) stats.seed = in.unsigned_integer(s, "seed", field + ".seed");
  stats.search_seed =
      s.contains("search_seed") ? in.unsigned_integer(s, "search_seed", field + ".search_seed") : stats.seed;
  if (s.contains("threads")) {
    stats.threads = integer(s, "threads", field);
    if (stats.threads < 1 || stats.threads > kMaxPlannerThreads)
      in.fail(field + ".threads", fmt::format("must be 1 to {}", kMaxPlannerThreads));
  }
  stats.best_gap = number(s, "best_gap", field);
  stats.repeated_motions = integer(s, "repeated_motions", field);
  stats.nearest_time_s = number(s, "nearest_time_s", field);
  stats.heap_bytes = difference(s, "heap_bytes", field);
  if (!s.contains("growth")) return stats;
  const json& growth = in.array(s, "growth", field + ".growth");
  for (std::size_t i = 0; i < growth.size(); ++i) {
    const std::string at = fmt::format("{}.growth[{}]", field, i);
    stats.growth.push_back({integer(growth[i], "nodes", at), integer(growth[i], "iterations", at),
                            number(growth[i], "time_s", at), number(growth[i], "nearest_time_s", at),
                            difference(growth[i], "heap_bytes", at)});
  }
  return stats;
}

namespace {

// nlohmann's DOM builder, refusing a second key in one object (nlohmann
// keeps the last of them silently). Its parser with a callback would see
// the keys too, but its end of every object scans the enclosing array:
// reading 10^6 samples took minutes.
class DomWithoutDuplicateKeys : public nlohmann::detail::json_sax_dom_parser<json> {
 public:
  DomWithoutDuplicateKeys(json& result, const std::string& name) : json_sax_dom_parser(result, true), name_(name) {}
  bool start_object(std::size_t elements) {
    keys_.emplace_back();
    return json_sax_dom_parser::start_object(elements);
  }
  bool end_object() {
    keys_.pop_back();
    return json_sax_dom_parser::end_object();
  }
  bool key(std::string& key) {
    if (!keys_.back().insert(key).second) throw InputError(name_, 0, key, "duplicate key");
    return json_sax_dom_parser::key(key);
  }

 private:
  const std::string& name_;
  std::vector<std::set<std::string>> keys_;
};

// Routes the parser's events to the document's builder, except inside the
// top-level array `streamed`: each of its elements is built alone, handed
// over and dropped, and the document keeps an empty array in its place.
class StreamingDom {
 public:
  StreamingDom(json& result, const std::string& name, std::string_view streamed, const ElementReader& element)
      : name_(name), streamed_(streamed), element_reader_(element), document_(result, name) {}

  bool null() {
    return value([](auto& d) { return d.null(); });
  }
  bool boolean(bool v) {
    return value([&](auto& d) { return d.boolean(v); });
  }
  bool number_integer(json::number_integer_t v) {
    return value([&](auto& d) { return d.number_integer(v); });
  }
  bool number_unsigned(json::number_unsigned_t v) {
    return value([&](auto& d) { return d.number_unsigned(v); });
  }
  bool number_float(json::number_float_t v, const std::string& s) {
    return value([&](auto& d) { return d.number_float(v, s); });
  }
  bool string(std::string& v) {
    return value([&](auto& d) { return d.string(v); });
  }
  bool binary(json::binary_t& v) {
    return value([&](auto& d) { return d.binary(v); });
  }
  bool start_object(std::size_t n) {
    return open([&](auto& d) { return d.start_object(n); });
  }
  bool start_array(std::size_t n) {
    if (!in_stream_ && depth_ == 1 && next_is_streamed_) {  // the streamed array itself
      next_is_streamed_ = false;
      in_stream_ = true;
      ++depth_;
      return document_.start_array(0);
    }
    return open([&](auto& d) { return d.start_array(n); });
  }
  bool end_object() {
    return close([](auto& d) { return d.end_object(); });
  }
  bool end_array() {
    if (in_stream_ && !element_) {  // the streamed array ends
      in_stream_ = false;
      --depth_;
      return document_.end_array();
    }
    return close([](auto& d) { return d.end_array(); });
  }
  bool key(std::string& k) {
    if (element_) return element_->key(k);
    next_is_streamed_ = depth_ == 1 && k == streamed_;
    return document_.key(k);
  }
  template <class Exception>
  bool parse_error(std::size_t position, const std::string& token, const Exception& e) {
    return document_.parse_error(position, token, e);  // throws e
  }

 private:
  // Events for the current element while one is being built, else for the
  // document; a scalar element is whole at once.
  template <class Event>
  bool value(Event event) {
    if (!in_stream_) {
      next_is_streamed_ = false;
      return event(document_);
    }
    if (!element_) begin_element();
    const bool ok = event(*element_);
    if (element_depth_ == 0) end_element();
    return ok;
  }
  template <class Event>
  bool open(Event event) {
    if (!in_stream_) {
      next_is_streamed_ = false;
      ++depth_;
      return event(document_);
    }
    if (!element_) begin_element();
    ++element_depth_;
    return event(*element_);
  }
  template <class Event>
  bool close(Event event) {
    if (!in_stream_) {
      --depth_;
      return event(document_);
    }
    const bool ok = event(*element_);
    if (--element_depth_ == 0) end_element();
    return ok;
  }
  void begin_element() {
    element_value_ = json();
    element_.emplace(element_value_, name_);
  }
  void end_element() {
    element_.reset();
    element_reader_(element_value_);
  }

  const std::string& name_;
  std::string_view streamed_;
  const ElementReader& element_reader_;
  DomWithoutDuplicateKeys document_;
  int depth_ = 0;                  // of the document's open objects and arrays
  bool next_is_streamed_ = false;  // the last key read was `streamed`, at the top level
  bool in_stream_ = false;
  std::optional<DomWithoutDuplicateKeys> element_;
  json element_value_;
  int element_depth_ = 0;
};

template <class Handler>
json parse_with(const std::string& text, const std::string& name, Handler& handler, json& result) {
  require_utf8(text, name);
  try {
    json::sax_parse(text, &handler);
  } catch (const json::exception& e) {
    throw InputError(name, 0, "(syntax)", e.what());
  }
  return std::move(result);
}

}  // namespace

json parse_json_text(const std::string& text, const std::string& name) {
  json result;
  DomWithoutDuplicateKeys dom(result, name);
  return parse_with(text, name, dom, result);
}

json parse_json_text(const std::string& text, const std::string& name, std::string_view streamed,
                     const ElementReader& element) {
  json result;
  StreamingDom dom(result, name, streamed, element);
  return parse_with(text, name, dom, result);
}

}  // namespace kinoatlas::detail
