#pragma once
/// @file
/// Errors that reach the user. The command line catches them at its boundary
/// and prints what() as one line; see docs/CLI.md for the exit codes.

#include <stdexcept>
#include <string>

namespace kinoatlas {

/// Bad input: a file, a field or a command-line value that is wrong.
/// what() reads "FILE:LINE: FIELD: PROBLEM" (parts that are unknown are left out).
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, std::string field, std::string problem);

  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 1-based; 0 when unknown
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_, field_, problem_;
  int line_;
};

/// A numerical procedure that could not do what was asked (Newton did not
/// converge, a singular system). Never silent: callers either handle it or
/// let it reach the user.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace kinoatlas
