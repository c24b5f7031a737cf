#pragma once
/// @file
/// Reading a planning problem (YAML, docs/PROBLEM_FORMAT.md).

#include <kinoatlas/planning/problem.hpp>

#include <string>

namespace kinoatlas {

/// Reads a problem file. The model path is relative to the problem file.
/// States within kStateTolerance of the manifold are projected silently;
/// further away they are an error unless `project_states: true`. Throws
/// InputError naming the file, line and field.
Problem load_problem(const std::string& path);

/// The same from text in memory; `name` stands for the file in errors, and
/// the model path is relative to `base_directory`.
Problem parse_problem(const std::string& yaml_text, const std::string& name, const std::string& base_directory = ".");

}  // namespace kinoatlas
