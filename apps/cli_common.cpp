#include "cli_common.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <optional>

namespace kinoatlas::cli {

namespace {

// The whole text as a number of type T, or nothing (std::from_chars: no
// locale, no clamping of values out of T's range).
template <typename T>
std::optional<T> parse_whole(const std::string& text) {
  T value{};
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  if (text.empty() || error != std::errc() || stop != end) return std::nullopt;
  return value;
}

}  // namespace

VecX parse_list(const std::string& text, const std::string& option) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    const std::optional<double> value = parse_whole<double>(item);
    if (!value || !std::isfinite(*value))
      throw InputError("command line", 0, option, fmt::format("'{}' is not a finite number", item));
    values.push_back(*value);
    start = end + 1;
  }
  return Eigen::Map<VecX>(values.data(), static_cast<Eigen::Index>(values.size()));
}

namespace {

CLI::Validator real_check(double lo, double hi, bool open_lo) {
  const std::string range = fmt::format("{}{}, {}]", open_lo ? "(" : "[", lo, hi);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const std::optional<double> x = parse_whole<double>(text);
        if (!x || !std::isfinite(*x)) return fmt::format("'{}' is not a finite number", text);
        if (*x < lo || *x > hi || (open_lo && *x == lo)) return fmt::format("{} is outside {}", text, range);
        return "";
      },
      "NUMBER in " + range);
}

}  // namespace

CLI::Validator number_in(double lo, double hi) { return real_check(lo, hi, false); }
CLI::Validator positive_up_to(double hi) { return real_check(0.0, hi, true); }

CLI::Validator whole_number_in(long long lo, long long hi) {
  const std::string range = fmt::format("[{}, {}]", lo, hi);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const std::optional<long long> x = parse_whole<long long>(text);
        if (!x || *x < lo || *x > hi) return fmt::format("'{}' is not a whole number in {}", text, range);
        return "";
      },
      "INTEGER in " + range);
}

std::vector<std::uint64_t> parse_seeds(const std::string& text, const std::string& option) {
  auto number = [&](const std::string& item) {
    const std::optional<long long> value = parse_whole<long long>(item);
    if (!value || *value < 0)
      throw InputError("command line", 0, option,
                       fmt::format("'{}' is not a seed (a whole number in [0, {}])", item, kMaxSeed));
    return static_cast<std::uint64_t>(*value);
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
      if (last < first || last - first >= kMaxSeeds)
        throw InputError("command line", 0, option, fmt::format("'{}' is not a range like 1-20", item));
      for (std::uint64_t s = first; s <= last; ++s) seeds.push_back(s);
    }
    if (seeds.size() > kMaxSeeds)
      throw InputError("command line", 0, option, fmt::format("more than {} seeds", kMaxSeeds));
    start = end + 1;
  }
  return seeds;
}

Objective objective_option(const std::string& name, const char* option) {
  Objective objective;
  if (!parse_objective(name, objective))
    throw InputError("command line", 0, option, "unknown objective '" + name + "' (time or effort)");
  return objective;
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

std::string one_line(const std::string& message) {
  std::string out;
  out.reserve(message.size());
  for (const char c : message) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '\n')
      out += "\\n";
    else if (c == '\t')
      out += "\\t";
    else if (byte < 0x20 || byte == 0x7f)
      out += fmt::format("\\x{:02x}", byte);
    else
      out += c;
  }
  return out;
}

PlannerKind planner_option(const std::string& name, const char* option) {
  PlannerKind kind;
  if (!parse_planner_kind(name, kind))
    throw InputError("command line", 0, option, "unknown planner '" + name + "' (" + planner_kind_names() + ")");
  try {
    require_planner_available(kind);
  } catch (const InputError& e) {
    rethrow_as_option(e, {{"planner", option}});
  }
  return kind;
}

}  // namespace kinoatlas::cli
