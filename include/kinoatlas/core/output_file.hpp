#pragma once
/// @file
/// Writing outputs whole or not at all: each text goes to a temporary file in
/// its target's directory, renamed over the target only once every output of
/// the call is completely written, so a failure leaves no partial output and
/// never destroys what was there. Devices and pipes (/dev/stdout) are written
/// in place.

#include <string>
#include <vector>

namespace kinoatlas {

/// An output a command will write, and the option (or field) that named it.
struct OutputPath {
  std::string option, path;
};

/// Checks outputs before the work that makes them: each path is not empty,
/// not a directory, in a directory that exists, not the same file as one of
/// `inputs` (after links) nor as another output. InputError naming the
/// option otherwise.
void require_writable_outputs(const std::vector<OutputPath>& outputs, const std::vector<std::string>& inputs);

struct OutputText {
  std::string path, text;
};

/// All the files, or (when one cannot be written) none of them. Throws
/// InputError naming the path that failed (no directory, no permission, a
/// full disk).
void write_files_atomically(const std::vector<OutputText>& files);
inline void write_file_atomically(const std::string& path, const std::string& text) {
  write_files_atomically({{path, text}});
}

}  // namespace kinoatlas
