#include "build_info.hpp"

#include <kinoatlas/core/version.hpp>

#include "build_commit.hpp"  // generated at every build: KINOATLAS_COMMIT

namespace kinoatlas {

std::string build_description() {
  return std::string("kinoatlas ") + library_version() +
         " (" KINOATLAS_COMMIT "), " KINOATLAS_COMPILER ", " KINOATLAS_BUILD_TYPE;
}

}  // namespace kinoatlas
