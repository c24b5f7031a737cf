#pragma once
// Writing an output file whole or not at all: the text goes to a temporary
// file in the same directory, which is renamed over the target only once it
// is completely written, so a failure never leaves a partial output and
// never destroys what was there.

#include <string>

namespace kinoatlas {

// Throws InputError naming `path` when it cannot be written (no such
// directory, no permission, a full disk).
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace kinoatlas
