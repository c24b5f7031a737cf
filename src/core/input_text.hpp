#pragma once
// The one way input files are read: the YAML and JSON readers both start
// here, so that every file-level failure (missing, a directory, a name the
// system refuses, too large, not UTF-8) is an InputError naming the file.
// Internal to the library.

#include <cstddef>
#include <string>
#include <string_view>

namespace kinoatlas::detail {

// Input files larger than this are refused: the largest plan files are a few
// megabytes, and a reader must not be made to allocate without bound.
inline constexpr std::size_t kMaxInputBytes = std::size_t{256} << 20;

// The whole file as text.
std::string read_input_file(const std::string& path);

// Throws InputError when a file name holds a NUL: a C string ends there, so
// "x.yaml\0junk" would open x.yaml (Python's strings may hold one).
void require_no_nul(const std::string& path);

// The first control character (below U+0020, or U+007F) of `text`, or -1:
// names and one-line texts that reach pages, tables and messages hold none.
int first_control_character(std::string_view text);

// Throws InputError naming `name` and the line of the first byte that is
// not part of valid UTF-8.
void require_utf8(const std::string& text, const std::string& name);

}  // namespace kinoatlas::detail
