#pragma once
// The build of a program (kinoatlas, bench_kernels), as its benchmark
// records state it.
#include <string>

namespace kinoatlas {

/// "kinoatlas 0.3.0 (1a2b3c4d5e6f), GNU 12.2.0, Release": the version, the
/// source tree's commit at build time (`git describe --always --dirty`,
/// "unknown" outside a git checkout), the compiler and the build type.
std::string build_description();

}  // namespace kinoatlas
