#include <kinoatlas/core/version.hpp>

#include "build_commit.hpp"  // generated at every build: KINOATLAS_COMMIT

namespace kinoatlas {

const char* library_version() { return KINOATLAS_VERSION; }

const char* build_description() {
  return "kinoatlas " KINOATLAS_VERSION " (" KINOATLAS_COMMIT "), " KINOATLAS_COMPILER ", " KINOATLAS_BUILD_TYPE;
}

}  // namespace kinoatlas
