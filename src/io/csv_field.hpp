#pragma once
// One CSV field as RFC 4180 writes it: quoted, with its quotes doubled,
// when it holds a comma, a quote or a line break. Internal to the writers.

#include <string>

namespace kinoatlas::detail {

inline std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + '"';
}

}  // namespace kinoatlas::detail
