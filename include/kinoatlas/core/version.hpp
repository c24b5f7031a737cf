#pragma once
/// @file
/// The library's version (the project's in CMakeLists.txt), and the build,
/// as benchmark records and logs state them.

namespace kinoatlas {

const char* library_version();  ///< "0.3.0"

/// "kinoatlas 0.3.0 (1a2b3c4d5e6f), GNU 12.2.0, Release": the version, the
/// source tree's commit at build time (`git describe --always --dirty`,
/// "unknown" outside a git checkout), the compiler and the build type.
const char* build_description();

}  // namespace kinoatlas
