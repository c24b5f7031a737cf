#pragma once
/// @file
/// Reading a mechanism description (YAML, see docs/MODEL_FORMAT.md).

#include <kinoatlas/model/model.hpp>

#include <string>

namespace kinoatlas {

/// Reads and validates a model file. Throws InputError naming the file, the
/// line and the field on any problem (missing or mistyped field, negative
/// mass, unknown link, a loop that is not a cycle, ...).
Model load_model(const std::string& path);

/// The same from text already in memory; `name` stands for the file in errors.
Model parse_model(const std::string& yaml_text, const std::string& name);

}  // namespace kinoatlas
