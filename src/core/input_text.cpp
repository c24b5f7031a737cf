#include "core/input_text.hpp"

#include <kinoatlas/core/error.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>

#include <iconv.h>

namespace kinoatlas::detail {

void require_no_nul(const std::string& path) {
  const std::size_t nul = path.find('\0');
  if (nul != std::string::npos)
    throw InputError(path.substr(0, nul) + "\\0...", 0, "", "a file name may not contain a NUL character");
}

std::string read_input_file(const std::string& path) {
  namespace fs = std::filesystem;
  require_no_nul(path);
  std::error_code ec;  // every query with an error code: a name too long is an input error, not a throw
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status))
    throw InputError(path, 0, "", fmt::format("cannot open file ({})", ec ? ec.message() : "no such file"));
  if (!fs::is_regular_file(status)) throw InputError(path, 0, "", "cannot open file (not a regular file)");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > kMaxInputBytes)
    throw InputError(
        path, 0, "",
        fmt::format("file of {} bytes is larger than the {} MiB an input may be", size, kMaxInputBytes >> 20));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", std::string("cannot open file (") + std::strerror(errno) + ")");
  // A read the system refuses (an I/O error; /proc/self/mem is a regular
  // file) throws from the stream buffer whatever the stream's mask.
  try {
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw InputError(path, 0, "", "cannot read the file");
    return text;
  } catch (const std::ios_base::failure& e) {
    throw InputError(path, 0, "", fmt::format("cannot read the file ({})", e.code().message()));
  }
}

int first_control_character(std::string_view text) {
  for (const char c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return static_cast<unsigned char>(c);
  return -1;
}

void require_utf8(const std::string& text, const std::string& name) {
  // glibc's iconv validates: converting UTF-8 to itself stops at the first
  // byte that is not valid UTF-8 (EILSEQ) or at a sequence cut short (EINVAL).
  const iconv_t converter = iconv_open("UTF-8", "UTF-8");
  if (converter == reinterpret_cast<iconv_t>(-1)) return;  // no converter: leave it to the parsers
  const std::unique_ptr<void, int (*)(iconv_t)> cd(converter, iconv_close);
  char* in = const_cast<char*>(text.data());
  std::size_t in_left = text.size();
  char buffer[4096];
  while (in_left > 0) {
    char* out = buffer;
    std::size_t out_left = sizeof buffer;
    if (iconv(cd.get(), &in, &in_left, &out, &out_left) != static_cast<std::size_t>(-1) || errno == E2BIG) continue;
    const std::size_t at = static_cast<std::size_t>(in - text.data());
    const int line =
        1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
    throw InputError(
        name, line, "(encoding)",
        fmt::format("not valid UTF-8 (byte 0x{:02X} at offset {})", static_cast<unsigned char>(text[at]), at));
  }
}

}  // namespace kinoatlas::detail
