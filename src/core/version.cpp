#include <kinoatlas/core/version.hpp>

namespace kinoatlas {

const char* library_version() { return KINOATLAS_VERSION; }

}  // namespace kinoatlas
