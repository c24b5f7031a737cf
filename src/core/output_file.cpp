#include <kinoatlas/core/error.hpp>
#include <kinoatlas/core/output_file.hpp>

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

namespace kinoatlas {

namespace {

[[noreturn]] void cannot_write(const std::string& path, int error) {
  throw InputError(path, 0, "", std::string("cannot write the file: ") + std::strerror(error));
}

// A device or pipe (/dev/stdout, /dev/null) is written to as it is: renaming
// a file over it would replace the device.
void write_directly(const std::string& path, const std::string& text) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (!out) cannot_write(path, errno);
  const bool written = std::fwrite(text.data(), 1, text.size(), out) == text.size() && std::fflush(out) == 0;
  const int error = errno;
  if (std::fclose(out) != 0 || !written) cannot_write(path, written ? errno : error);
}

}  // namespace

void write_file_atomically(const std::string& path, const std::string& text) {
  if (path.empty()) throw InputError("", 0, "", "an output file name is empty");
  namespace fs = std::filesystem;
  std::error_code ec;  // the queries below report a missing file as not_found (and in ec)
  fs::path target(path);
  // A link is followed: the file it names is replaced, the link stays.
  if (fs::is_symlink(fs::symlink_status(target, ec))) {
    const fs::path linked = fs::read_symlink(target, ec);
    target = linked.is_absolute() ? linked : target.parent_path() / linked;
  }
  const fs::file_status status = fs::status(target, ec);
  if (fs::is_directory(status)) throw InputError(path, 0, "", "is a directory, not a file");
  if (fs::exists(status) && !fs::is_regular_file(status)) return write_directly(path, text);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string temporary = fmt::format("{}/.{}.XXXXXX", dir.string(), target.filename().string());
  const int fd = mkstemp(temporary.data());
  if (fd < 0) cannot_write(path, errno);
  // mkstemp makes the file private; give it the permissions of a new file.
  const mode_t mask = umask(0);
  umask(mask);
  fchmod(fd, 0666 & ~mask);
  std::FILE* out = fdopen(fd, "w");
  const bool written = out && std::fwrite(text.data(), 1, text.size(), out) == text.size() &&
                       std::fflush(out) == 0 && fsync(fd) == 0;
  const int saved = errno;
  const bool closed = out ? std::fclose(out) == 0 : close(fd) == 0;
  if (!written || !closed || std::rename(temporary.c_str(), target.c_str()) != 0) {
    const int error = !written ? saved : errno;
    std::remove(temporary.c_str());
    cannot_write(path, error);
  }
}

}  // namespace kinoatlas
