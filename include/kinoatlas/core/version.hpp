#pragma once
/// @file
/// The library's version (the project's in CMakeLists.txt), as benchmark
/// records and logs state it.

namespace kinoatlas {

const char* library_version();  ///< "0.3.0"

}  // namespace kinoatlas
