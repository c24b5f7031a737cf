#include <kinoatlas/core/error.hpp>
#include <kinoatlas/core/output_file.hpp>

#include "core/input_text.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

namespace kinoatlas {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void cannot_write(const std::string& path, int error) {
  throw InputError(path, 0, "", std::string("cannot write the file: ") + std::strerror(error));
}

// The file a path names: a link is followed (the file it names is replaced,
// the link stays).
fs::path target_of(const std::string& path) {
  std::error_code ec;  // every query with an error code: a missing file is not an error here
  fs::path target(path);
  if (fs::is_symlink(fs::symlink_status(target, ec))) {
    const fs::path linked = fs::read_symlink(target, ec);
    target = linked.is_absolute() ? linked : target.parent_path() / linked;
  }
  return target;
}

bool is_device(const fs::path& target) {
  std::error_code ec;
  const fs::file_status status = fs::status(target, ec);
  return fs::exists(status) && !fs::is_regular_file(status) && !fs::is_directory(status);
}

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::equivalent(a, b, ec)) return true;  // both exist: the same inode
  const fs::path ca = fs::weakly_canonical(a, ec);
  if (ec) return false;
  const fs::path cb = fs::weakly_canonical(b, ec);
  return !ec && ca == cb;
}

// A device or pipe is written to as it is: renaming a file over it would
// replace the device.
void write_directly(const std::string& path, const std::string& text) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (!out) cannot_write(path, errno);
  const bool written = std::fwrite(text.data(), 1, text.size(), out) == text.size() && std::fflush(out) == 0;
  const int error = errno;
  if (std::fclose(out) != 0 || !written) cannot_write(path, written ? errno : error);
}

// The text in a new temporary file beside `target`; returns its name.
std::string write_temporary(const std::string& path, const fs::path& target, const std::string& text) {
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string temporary = fmt::format("{}/.{}.XXXXXX", dir.string(), target.filename().string());
  const int fd = mkstemp(temporary.data());
  if (fd < 0) cannot_write(path, errno);
  // mkstemp makes the file private; give it the permissions of a new file.
  const mode_t mask = umask(0);
  umask(mask);
  fchmod(fd, 0666 & ~mask);
  std::FILE* out = fdopen(fd, "w");
  const bool written =
      out && std::fwrite(text.data(), 1, text.size(), out) == text.size() && std::fflush(out) == 0 && fsync(fd) == 0;
  const int saved = errno;
  const bool closed = out ? std::fclose(out) == 0 : close(fd) == 0;
  if (!written || !closed) {
    std::remove(temporary.c_str());
    cannot_write(path, !written ? saved : errno);
  }
  return temporary;
}

// While the files are written and renamed, an interrupt (SIGINT, SIGTERM,
// SIGHUP) waits on this thread: taken between the temporary's creation and
// its rename or removal it would leave the temporary behind. It is delivered
// as the writing ends, with every file in place or none.
class InterruptsHeld {
 public:
  InterruptsHeld() {
    sigset_t held;
    sigemptyset(&held);
    for (int signal : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&held, signal);
    pthread_sigmask(SIG_BLOCK, &held, &before_);
  }
  ~InterruptsHeld() { pthread_sigmask(SIG_SETMASK, &before_, nullptr); }
  InterruptsHeld(const InterruptsHeld&) = delete;
  InterruptsHeld& operator=(const InterruptsHeld&) = delete;

 private:
  sigset_t before_;
};

}  // namespace

void require_writable_outputs(const std::vector<OutputPath>& outputs, const std::vector<std::string>& inputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const std::string& option = outputs[i].option;
    const std::string& path = outputs[i].path;
    auto refuse = [&](const std::string& why) { throw InputError("command line", 0, option, why); };
    if (path.empty()) refuse("the output file name is empty");
    const fs::path target = target_of(path);
    std::error_code ec;
    if (fs::is_directory(target, ec)) refuse(fmt::format("'{}' is a directory, not a file", path));
    if (is_device(target)) continue;  // /dev/null may be every output
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    if (!fs::is_directory(dir, ec)) refuse(fmt::format("'{}': no directory '{}'", path, dir.string()));
    for (const std::string& input : inputs)
      if (!input.empty() && same_file(target, input))
        refuse(fmt::format("'{}' is an input ('{}'): it would be destroyed", path, input));
    for (std::size_t j = 0; j < i; ++j)
      if (same_file(target, target_of(outputs[j].path)))
        refuse(fmt::format("'{}' is also the output of {}", path, outputs[j].option));
  }
}

void write_files_atomically(const std::vector<OutputText>& files) {
  struct Pending {
    std::string temporary;
    fs::path target;
  };
  std::vector<Pending> pending;
  const InterruptsHeld held;
  try {
    for (const auto& [path, text] : files) {
      if (path.empty()) throw InputError("", 0, "", "an output file name is empty");
      detail::require_no_nul(path);
      const fs::path target = target_of(path);
      std::error_code ec;
      if (fs::is_directory(target, ec)) throw InputError(path, 0, "", "is a directory, not a file");
      if (!is_device(target)) pending.push_back({write_temporary(path, target, text), target});
    }
    // Every regular output is written; devices now, then the renames.
    for (const auto& [path, text] : files)
      if (is_device(target_of(path))) write_directly(path, text);
  } catch (...) {
    for (const Pending& p : pending) std::remove(p.temporary.c_str());
    throw;
  }
  for (std::size_t i = 0; i < pending.size(); ++i)
    if (std::rename(pending[i].temporary.c_str(), pending[i].target.c_str()) != 0) {
      const int error = errno;
      for (std::size_t j = i; j < pending.size(); ++j) std::remove(pending[j].temporary.c_str());
      cannot_write(pending[i].target.string(), error);
    }
}

}  // namespace kinoatlas
