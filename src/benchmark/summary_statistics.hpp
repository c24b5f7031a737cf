#pragma once
// The median, least and largest of a benchmark's figures, and text in a
// cell (the tables of benchmark.cpp and benchmark_summary.cpp). Internal to
// the library.
#include <algorithm>
#include <string>
#include <vector>

namespace kinoatlas::detail {

struct Summary {
  double median = 0, min = 0, max = 0;
};

// All zero for no values.
inline Summary summarise(std::vector<double> values) {
  if (values.empty()) return {};
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  const double median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  return {median, values.front(), values.back()};
}

// Text from a record or a message in a Markdown table cell: one line, a `|`
// (which would end the cell) escaped.
inline std::string table_cell(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : c == '\n' ? std::string(" ") : std::string(1, c);
  return out;
}

}  // namespace kinoatlas::detail
