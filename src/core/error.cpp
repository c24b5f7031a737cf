#include <kinoatlas/core/error.hpp>

namespace kinoatlas {

namespace {
std::string compose(const std::string& file, int line, const std::string& field, const std::string& problem) {
  std::string text;
  if (!file.empty()) {
    text.append(file);
    if (line > 0) text.append(":").append(std::to_string(line));
    text.append(": ");
  }
  if (!field.empty()) text.append(field).append(": ");
  return text.append(problem);
}
}  // namespace

InputError::InputError(std::string file, int line, std::string field, std::string problem)
    : std::runtime_error(compose(file, line, field, problem)),
      file_(std::move(file)),
      field_(std::move(field)),
      problem_(std::move(problem)),
      line_(line) {}

}  // namespace kinoatlas
