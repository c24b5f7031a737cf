#include <kinoatlas/core/error.hpp>
#include <kinoatlas/core/output_file.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

namespace kinoatlas {

void write_file_atomically(const std::string& path, const std::string& text) {
  if (path.empty()) throw InputError("", 0, "", "an output file name is empty");
  const std::filesystem::path target(path);
  if (std::filesystem::is_directory(target)) throw InputError(path, 0, "", "is a directory, not a file");
  const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : ".";
  std::string temporary = (dir / ("." + target.filename().string() + ".XXXXXX")).string();
  const int fd = mkstemp(temporary.data());
  if (fd < 0) throw InputError(path, 0, "", std::string("cannot write the file: ") + std::strerror(errno));
  // mkstemp makes the file private; give it the permissions of a new file.
  const mode_t mask = umask(0);
  umask(mask);
  fchmod(fd, 0666 & ~mask);
  std::FILE* out = fdopen(fd, "w");
  const bool written = out && std::fwrite(text.data(), 1, text.size(), out) == text.size() &&
                       std::fflush(out) == 0 && fsync(fd) == 0;
  const int saved = errno;
  if (out) std::fclose(out); else close(fd);
  if (!written || std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = written ? errno : saved;
    std::remove(temporary.c_str());
    throw InputError(path, 0, "", std::string("cannot write the file: ") + std::strerror(error));
  }
}

}  // namespace kinoatlas
