#include "geometry/input_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fmt/format.h>

namespace stewie::geometry {
namespace {
std::string size_text(std::uintmax_t b) {
  if (b >= (std::uintmax_t{1} << 30)) return fmt::format("{:.1f} GiB", static_cast<double>(b) / (1u << 30));
  if (b >= (std::uintmax_t{1} << 20)) return fmt::format("{:.1f} MiB", static_cast<double>(b) / (1u << 20));
  return fmt::format("{} bytes", b);
}
const char* kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a folder";
  if (S_ISFIFO(m)) return "a FIFO (named pipe)";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}
}  // namespace

void check_input_file(const std::string& path, std::uintmax_t max_bytes, const char* what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw InputFileError(fmt::format("{}: cannot open the {}: {}", path, what, std::strerror(errno)));
  }
  if (!S_ISREG(st.st_mode)) {
    throw InputFileError(fmt::format("{}: the {} is {}; expected a regular file", path, what, kind_of(st.st_mode)));
  }
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  if (size > max_bytes) {
    throw InputFileError(fmt::format("{}: the {} has {}; stewie reads at most {} of a {}", path, what, size_text(size),
                                     size_text(max_bytes), what));
  }
}

void check_text_file(const std::string& path, std::uintmax_t max_bytes, const char* what) {
  check_input_file(path, max_bytes, what);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputFileError(fmt::format("{}: cannot open the {}: {}", path, what, std::strerror(errno)));
  char buf[65536];
  const std::size_t n = std::fread(buf, 1, sizeof buf, f);
  std::fclose(f);
  // Text has no NUL, and few control bytes besides tab, CR, LF and form feed.
  std::size_t control = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto u = static_cast<unsigned char>(buf[i]);
    if (u == 0) {
      control = n;
      break;
    }
    if (u < 0x20 && u != '\t' && u != '\n' && u != '\r' && u != '\f') ++control;
  }
  if (n > 0 && control * 10 > n) {
    throw InputFileError(fmt::format("{}: is a binary file, not a {} (a text file)", path, what));
  }
}

std::string read_text_file(const std::string& path, std::uintmax_t max_bytes, const char* what) {
  check_text_file(path, max_bytes, what);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputFileError(fmt::format("{}: cannot open the {}: {}", path, what, std::strerror(errno)));
  std::string text;
  char buf[65536];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) {
    text.append(buf, n);
    if (text.size() > max_bytes) break;  // it grew while being read
  }
  const bool failed = std::ferror(f);
  std::fclose(f);
  if (failed) throw InputFileError(fmt::format("{}: cannot read the {}: {}", path, what, std::strerror(errno)));
  if (text.size() > max_bytes) {
    throw InputFileError(fmt::format("{}: the {} grew past {} while it was read", path, what, size_text(max_bytes)));
  }
  return text;
}

}  // namespace stewie::geometry
