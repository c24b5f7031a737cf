#include "cli_common.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

namespace kinoatlas::cli {

VecX parse_list(const std::string& text, const std::string& option) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    char* stop = nullptr;
    const double value = std::strtod(item.c_str(), &stop);
    if (item.empty() || stop != item.c_str() + item.size())
      throw InputError("command line", 0, option, fmt::format("'{}' is not a number", item));
    if (!std::isfinite(value))
      throw InputError("command line", 0, option, fmt::format("'{}' is not a finite number", item));
    values.push_back(value);
    start = end + 1;
  }
  return Eigen::Map<VecX>(values.data(), static_cast<Eigen::Index>(values.size()));
}

std::vector<std::uint64_t> parse_seeds(const std::string& text, const std::string& option) {
  auto number = [&](const std::string& item) {
    char* stop = nullptr;
    const long long value = std::strtoll(item.c_str(), &stop, 10);
    if (item.empty() || stop != item.c_str() + item.size() || value < 0)
      throw InputError("command line", 0, option, fmt::format("'{}' is not a seed (a whole number >= 0)", item));
    return static_cast<std::uint64_t>(value);
  };
  std::vector<std::uint64_t> seeds;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    const std::size_t dash = item.find('-');
    if (dash == std::string::npos) {
      seeds.push_back(number(item));
    } else {
      const std::uint64_t first = number(item.substr(0, dash)), last = number(item.substr(dash + 1));
      if (last < first || last - first > 100000)
        throw InputError("command line", 0, option, fmt::format("'{}' is not a range like 1-20", item));
      for (std::uint64_t s = first; s <= last; ++s) seeds.push_back(s);
    }
    start = end + 1;
  }
  return seeds;
}

bool positive_override(const std::optional<double>& value, const char* option) {
  if (!value) return false;
  if (!(*value > 0) || !std::isfinite(*value)) throw InputError("command line", 0, option, "must be positive");
  return true;
}

}  // namespace kinoatlas::cli

namespace kinoatlas::cli {

void rethrow_as_option(const InputError& error, const OptionFields& options, const std::string& file) {
  if (error.file() == file)
    for (const auto& [field, option] : options)
      if (error.field() == field) throw InputError("command line", 0, option, error.problem());
  throw error;
}

void validate_overrides(const Problem& problem, const OptionFields& overrides) {
  try {
    validate_problem(problem);
  } catch (const InputError& e) {
    rethrow_as_option(e, overrides, problem.source);
  }
}

PlannerKind planner_option(const std::string& name, const char* option) {
  PlannerKind kind;
  if (!parse_planner_kind(name, kind))
    throw InputError("command line", 0, option,
                     "unknown planner '" + name + "' (atlas-rrt, ompl-kpiece, ompl-sst, ompl-rrt)");
  try {
    require_planner_available(kind);
  } catch (const InputError& e) {
    rethrow_as_option(e, {{"planner", option}});
  }
  return kind;
}

}  // namespace kinoatlas::cli
