#include "loads/loop/pil.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <type_traits>
#include <vector>

namespace stewie::loads {
namespace lockstep = firmware::lockstep;

static_assert(std::is_trivially_copyable_v<lockstep::Request> && std::is_trivially_copyable_v<lockstep::Reply> &&
                  std::is_trivially_copyable_v<control::ControllerConfig>,
              "the link sends these as bytes");

namespace {
constexpr double kAnswerTimeout_s = 60.0;  // a tick costs QEMU well under a millisecond

std::string find_on_path(const char* name) {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  for (std::string dir; std::getline(ss, dir, ':');) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/" + name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// waitpid that retries on EINTR; returns its result.
pid_t wait_for(pid_t pid, int* status, int options) {
  pid_t r;
  do {
    r = waitpid(pid, status, options);
  } while (r < 0 && errno == EINTR);
  return r;
}
}  // namespace

std::string pil_image_path() {
  if (const char* env = std::getenv("STEWIE_PIL_ELF"); env && *env) return env;
  // The build configures where the image lies relative to the stewie binary's folder
  // (STEWIE_PIL_IMAGE); a test binary lives one folder below it.
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return STEWIE_PIL_IMAGE;
  const std::filesystem::path here = self.parent_path();
  for (const auto& dir : {here, here.parent_path()}) {
    const std::filesystem::path candidate = dir / STEWIE_PIL_IMAGE;
    if (std::filesystem::exists(candidate, ec)) return candidate.string();
  }
  return (here / STEWIE_PIL_IMAGE).string();
}

PilLink::PilLink(const control::ControllerConfig& config, const std::string& image) {
  try {
    start(config, image);
  } catch (...) {
    stop_qemu();
    remove_folder();
    throw;
  }
}

void PilLink::start(const control::ControllerConfig& config, const std::string& image) {
  const std::string qemu = find_on_path("qemu-system-arm");
  if (qemu.empty()) {
    throw std::runtime_error("controller: pil needs qemu-system-arm on PATH (Debian package qemu-system-arm; ./stewie installs it)");
  }
  if (access(image.c_str(), R_OK) != 0) {
    throw std::runtime_error(fmt::format("controller: pil needs the firmware's Cortex-M7 image {}, which is missing: build it "
                                         "with ./stewie run or ./stewie test (target firmware_m7), or point STEWIE_PIL_ELF at one",
                                         image));
  }
  const char* tmp = std::getenv("TMPDIR");
  std::string templ = std::string(tmp && *tmp ? tmp : "/tmp") + "/stewie-pil-XXXXXX";
  if (!mkdtemp(templ.data())) throw std::runtime_error(fmt::format("processor in the loop: cannot make a folder in {}: {}", templ, std::strerror(errno)));
  dir_ = templ;
  const std::string to = dir_ + "/to_target", from = dir_ + "/from_target";
  if (mkfifo(to.c_str(), 0600) != 0 || mkfifo(from.c_str(), 0600) != 0) {
    fail(fmt::format("cannot make the FIFOs in {}: {}", dir_, std::strerror(errno)));
  }
  // Both ends open before QEMU starts, so that neither side's open() waits for the other: ours
  // to read without blocking; ours to write read-write (Linux opens a FIFO so at once) and
  // non-blocking, so that a QEMU that stops reading is noticed instead of hanging a write.
  from_fd_ = ::open(from.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  to_fd_ = ::open(to.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (from_fd_ < 0 || to_fd_ < 0) fail(fmt::format("cannot open the FIFOs in {}: {}", dir_, std::strerror(errno)));

  const std::string log = dir_ + "/qemu.log";
  std::vector<std::string> args = {qemu, "-M", "mps2-an500", "-display", "none", "-serial", "null",
                                   "-monitor", "none", "-semihosting-config", "enable=on,target=native",
                                   "-icount", "shift=0,sleep=off", "-kernel", image};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ < 0) fail(fmt::format("cannot start QEMU: {}", std::strerror(errno)));
  if (pid_ == 0) {
    // The child: only async-signal-safe calls (system calls) until execv. QEMU goes with us if
    // we die first.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(125);
    if (chdir(dir_.c_str()) != 0) _exit(126);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (null_fd < 0 || log_fd < 0) _exit(126);
    dup2(null_fd, 0);
    dup2(log_fd, 1);
    dup2(log_fd, 2);
    execv(argv[0], argv.data());
    _exit(127);
  }
  // The handshake: the image refuses another protocol or configuration size before reading
  // the configuration, and answers with a checksum of what it got.
  lockstep::Request hello;
  hello.kind = lockstep::kConfigure;
  hello.tick_ms = lockstep::kProtocolVersion;
  hello.time_us = sizeof config;
  send(hello);
  write_bytes(&config, sizeof config);
  const lockstep::Reply& r = drain([](const lockstep::Reply&) {});
  if (r.kind != lockstep::kConfigure || r.version != lockstep::kProtocolVersion || r.config_bytes != sizeof config) {
    fail(fmt::format("the image {} speaks protocol {} with a {}-byte configuration; this stewie speaks {} with {} bytes: "
                     "rebuild the image (./stewie test)",
                     image, r.version, r.config_bytes, lockstep::kProtocolVersion, sizeof config));
  }
  if (r.config_checksum != lockstep::config_checksum(config)) {
    fail(fmt::format("the image {} received a different configuration (checksum {:08x}, sent {:08x})", image,
                     r.config_checksum, lockstep::config_checksum(config)));
  }
}

PilLink::~PilLink() {
  if (pid_ > 0 && failure_.empty()) {
    lockstep::Request quit;
    quit.kind = lockstep::kQuit;
    ssize_t ignored = ::write(to_fd_, &quit, sizeof quit);  // non-blocking: a full pipe drops it
    (void)ignored;
    int status = 0;
    for (int i = 0; i < 200 && pid_ > 0; ++i) {
      if (wait_for(pid_, &status, WNOHANG) == pid_) pid_ = -1;
      else usleep(10000);
    }
  }
  stop_qemu();
  remove_folder();
}

void PilLink::stop_qemu() {
  if (pid_ > 0) {
    int status = 0;
    if (wait_for(pid_, &status, WNOHANG) == 0) {
      kill(pid_, SIGKILL);
      wait_for(pid_, &status, 0);
    }
    pid_ = -1;
  }
  if (to_fd_ >= 0) ::close(to_fd_), to_fd_ = -1;
  if (from_fd_ >= 0) ::close(from_fd_), from_fd_ = -1;
}

void PilLink::remove_folder() {
  if (dir_.empty()) return;
  std::error_code ignored;  // the FIFOs, QEMU's log, and whatever else the image wrote there
  std::filesystem::remove_all(dir_, ignored);
  dir_.clear();
}

std::string PilLink::qemu_output() const {
  std::ifstream in(dir_ + "/qemu.log");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  if (s.size() > 2000) s = "..." + s.substr(s.size() - 2000);
  return s.empty() ? std::string("(QEMU printed nothing)") : s;
}

void PilLink::fail(const std::string& why) {
  std::string msg = "processor in the loop: " + why;
  if (pid_ > 0) {
    int status = 0;
    const pid_t r = wait_for(pid_, &status, WNOHANG);
    if (r == pid_ && WIFEXITED(status)) {
      msg += fmt::format(" (QEMU exited with code {})", WEXITSTATUS(status));
      pid_ = -1;
    } else if (r == pid_ && WIFSIGNALED(status)) {
      msg += fmt::format(" (QEMU was killed by signal {})", WTERMSIG(status));
      pid_ = -1;
    }
    if (!dir_.empty()) msg += "; QEMU said: " + qemu_output();
  }
  failure_ = msg;
  pending_ = 0;
  stop_qemu();
  throw std::runtime_error(msg);
}

void PilLink::send(const lockstep::Request& request) {
  if (!failure_.empty()) throw std::runtime_error(failure_);
  write_bytes(&request, sizeof request);
  ++pending_;
}

void PilLink::write_bytes(const void* data, std::size_t n) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(to_fd_, p, n);
    if (w > 0) {
      p += w;
      n -= static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EINTR) fail(fmt::format("writing to QEMU failed: {}", std::strerror(errno)));
    // The pipe is full: QEMU is behind, or stopped reading.
    int status = 0;
    if (wait_for(pid_, &status, WNOHANG) == pid_) fail("QEMU stopped while requests were owed to it");
    pollfd pfd{to_fd_, POLLOUT, 0};
    ::poll(&pfd, 1, 100);
    if (seconds_since(t0) > kAnswerTimeout_s) fail(fmt::format("QEMU read no request for {:.0f} s", seconds_since(t0)));
  }
  wall_s_ += seconds_since(t0);
}

void PilLink::receive_one() {
  const auto t0 = std::chrono::steady_clock::now();
  auto* p = reinterpret_cast<char*>(&last_);
  std::size_t got = 0;
  while (got < sizeof last_) {
    const ssize_t r = ::read(from_fd_, p + got, sizeof last_ - got);
    if (r > 0) {
      got += static_cast<std::size_t>(r);
      continue;
    }
    if (r < 0 && errno != EAGAIN && errno != EINTR) fail(fmt::format("reading from QEMU failed: {}", std::strerror(errno)));
    // r == 0 (no writer yet, or no longer) or nothing yet: is QEMU still there? (Without a
    // writer poll() returns at once: the sleep keeps this from spinning while QEMU starts.)
    if (r == 0) usleep(1000);
    int status = 0;
    if (wait_for(pid_, &status, WNOHANG) == pid_) {
      const std::string how = WIFEXITED(status) ? fmt::format("exited with code {}", WEXITSTATUS(status))
                                                : fmt::format("was killed by signal {}", WTERMSIG(status));
      pid_ = -1;
      fail(fmt::format("QEMU {} with {} replies owed; QEMU said: {}", how, pending_, qemu_output()));
    }
    pollfd pfd{from_fd_, POLLIN, 0};
    ::poll(&pfd, 1, 100);
    if (seconds_since(t0) > kAnswerTimeout_s) fail(fmt::format("no reply from QEMU for {:.0f} s", seconds_since(t0)));
  }
  --pending_;
  wall_s_ += seconds_since(t0);
}

}  // namespace stewie::loads
