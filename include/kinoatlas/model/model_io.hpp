#pragma once
/// @file
/// Reading a mechanism description (YAML, see docs/MODEL_FORMAT.md).

#include <kinoatlas/model/model.hpp>

#include <string>

namespace kinoatlas {

/// Reads and validates a model file: YAML, or MJCF for a path ending in
/// .xml or .mjcf (model/mjcf_import.hpp). Throws InputError naming the
/// file, the line and the field on any problem (missing or mistyped field,
/// negative mass, unknown link, a loop that is not a cycle, ...).
Model load_model(const std::string& path);

/// The model format's text of a model file: a YAML file's own, an MJCF
/// file's as imported (what load_model parses).
std::string model_file_text(const std::string& path);

/// Whether load_model reads `path` as MJCF (.xml, .mjcf).
bool is_mjcf_path(const std::string& path);

/// The same from text already in memory; `name` stands for the file in errors.
Model parse_model(const std::string& yaml_text, const std::string& name);

}  // namespace kinoatlas
