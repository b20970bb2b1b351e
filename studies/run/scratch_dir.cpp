#include "studies/run/scratch_dir.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <stdexcept>
#include <system_error>

namespace stewie::studies {
namespace fs = std::filesystem;
namespace {
constexpr const char* kLockFile = ".lock";

// A folder whose lock nobody holds belongs to a run that has ended (or is being made right now:
// its maker takes the lock before anything else, so a folder with no lock file yet is left).
bool is_dead(const fs::path& dir) {
  const fs::path lock = dir / kLockFile;
  const int fd = ::open(lock.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return false;
  const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  ::close(fd);
  return free;
}

// write_report()'s own folders beside the reports, DIR/.<study>.tmp-<pid>-<n> and
// DIR/.<study>.old-<pid>-<n>: left behind only when their writer was killed mid-write.
bool is_dead_writers(const std::string& name) {
  if (name.size() < 2 || name[0] != '.') return false;
  std::size_t at = name.rfind(".tmp-");
  if (at == std::string::npos) at = name.rfind(".old-");
  if (at == std::string::npos || at == 0) return false;
  const std::string rest = name.substr(at + 5);
  const std::size_t dash = rest.find('-');
  if (dash == std::string::npos || dash == 0) return false;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    if (i != dash && (rest[i] < '0' || rest[i] > '9')) return false;
  }
  const long pid = std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
  return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}
}  // namespace

ScratchDir::ScratchDir(const std::string& out_dir) {
  const fs::path out = fs::path(out_dir.empty() ? "." : out_dir);
  const fs::path root = out / ".stewie-tmp";
  std::error_code ec;
  if (!fs::exists(out, ec)) created_out_ = fs::absolute(out, ec).string();  // removed again if it stays empty
  fs::create_directories(root, ec);
  if (ec) throw std::runtime_error(fmt::format("{}: cannot make the run's temporary folder: {}", root.string(), ec.message()));

  // The dead runs' folders first (a SIGKILLed envelope leaves its rows behind).
  for (const auto& e : fs::directory_iterator(root, ec)) {
    if (e.is_directory(ec) && is_dead(e.path())) {
      fs::remove_all(e.path(), ec);
      if (!ec) ++stale_removed_;
    }
  }

  for (const auto& e : fs::directory_iterator(root.parent_path(), ec)) {
    if (e.is_directory(ec) && is_dead_writers(e.path().filename().string())) {
      fs::remove_all(e.path(), ec);
      if (!ec) ++stale_removed_;
    }
  }

  static std::atomic<int> serial{0};
  const fs::path dir = root / fmt::format("{}-{}", ::getpid(), serial.fetch_add(1));
  fs::create_directory(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("{}: cannot make the run's temporary folder: {}", dir.string(), ec.message()));
  lock_fd_ = ::open((dir / kLockFile).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0 || ::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    fs::remove_all(dir, ec);
    throw std::runtime_error(fmt::format("{}: cannot lock the run's temporary folder: {}", dir.string(), std::strerror(err)));
  }
  path_ = fs::absolute(dir).string();
  if (const char* t = std::getenv("TMPDIR")) had_tmpdir_ = true, previous_tmpdir_ = t;
  ::setenv("TMPDIR", path_.c_str(), 1);
}

ScratchDir::~ScratchDir() {
  if (had_tmpdir_) ::setenv("TMPDIR", previous_tmpdir_.c_str(), 1);
  else ::unsetenv("TMPDIR");
  std::error_code ec;
  fs::remove_all(path_, ec);
  if (lock_fd_ >= 0) ::close(lock_fd_);
  // The parent goes too when no other run uses it (remove fails on a non-empty folder), and
  // --out when this run made it and wrote nothing there (a study refused before it ran).
  fs::remove(fs::path(path_).parent_path(), ec);
  if (!created_out_.empty()) fs::remove(created_out_, ec);
}

}  // namespace stewie::studies
