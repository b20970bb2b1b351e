#include "loads/pil.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace stewie::loads {
namespace lockstep = firmware::lockstep;

static_assert(std::is_trivially_copyable_v<lockstep::Request> && std::is_trivially_copyable_v<lockstep::Reply> &&
                  std::is_trivially_copyable_v<control::ControllerConfig>,
              "the link sends these as bytes");

namespace {
constexpr double kAnswerTimeout_s = 60.0;  // a tick costs QEMU well under a millisecond

bool executable_on_path(const char* name) {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  for (std::string dir; std::getline(ss, dir, ':');) {
    if (!dir.empty() && access((dir + "/" + name).c_str(), X_OK) == 0) return true;
  }
  return false;
}

void write_all(int fd, const void* data, std::size_t n) {
  const auto* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw std::runtime_error(fmt::format("processor in the loop: writing to QEMU failed: {}", std::strerror(errno)));
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}
}  // namespace

std::string pil_image_path() {
  if (const char* env = std::getenv("STEWIE_PIL_ELF"); env && *env) return env;
  return STEWIE_PIL_ELF;
}

PilLink::PilLink(const control::ControllerConfig& config, const std::string& image) {
  if (!executable_on_path("qemu-system-arm")) {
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
  // to read without blocking, ours to write read-write (Linux opens a FIFO so at once).
  from_fd_ = ::open(from.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  to_fd_ = ::open(to.c_str(), O_RDWR | O_CLOEXEC);
  if (from_fd_ < 0 || to_fd_ < 0) fail(fmt::format("cannot open the FIFOs in {}: {}", dir_, std::strerror(errno)));

  const std::string log = dir_ + "/qemu.log";
  std::vector<std::string> args = {"qemu-system-arm", "-M", "mps2-an500", "-display", "none", "-serial", "null",
                                   "-monitor", "none", "-semihosting-config", "enable=on,target=native",
                                   "-icount", "shift=0,sleep=off", "-kernel", image};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_ = fork();
  if (pid_ < 0) fail(fmt::format("cannot start QEMU: {}", std::strerror(errno)));
  if (pid_ == 0) {
    // The child: only async-signal-safe calls until exec.
    if (chdir(dir_.c_str()) != 0) _exit(126);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (null_fd < 0 || log_fd < 0) _exit(126);
    dup2(null_fd, 0);
    dup2(log_fd, 1);
    dup2(log_fd, 2);
    execvp(argv[0], argv.data());
    _exit(127);
  }
  lockstep::Request hello;
  hello.kind = lockstep::kConfigure;
  send(hello);
  write_all(to_fd_, &config, sizeof config);
  const lockstep::Reply& r = drain([](const lockstep::Reply&) {});
  if (r.kind != lockstep::kConfigure || r.version != lockstep::kProtocolVersion || r.config_bytes != sizeof config) {
    fail(fmt::format("the image {} speaks protocol {} with a {}-byte configuration; this stewie speaks {} with {} bytes: "
                     "rebuild the image (./stewie test)",
                     image, r.version, r.config_bytes, lockstep::kProtocolVersion, sizeof config));
  }
}

PilLink::~PilLink() {
  if (pid_ > 0) {
    lockstep::Request quit;
    quit.kind = lockstep::kQuit;
    ssize_t ignored = ::write(to_fd_, &quit, sizeof quit);
    (void)ignored;
    int status = 0;
    bool gone = false;
    for (int i = 0; i < 200 && !gone; ++i) {
      gone = waitpid(pid_, &status, WNOHANG) == pid_;
      if (!gone) usleep(10000);
    }
    if (!gone) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
    }
  }
  if (to_fd_ >= 0) ::close(to_fd_);
  if (from_fd_ >= 0) ::close(from_fd_);
  if (!dir_.empty()) {
    for (const char* f : {"/to_target", "/from_target", "/qemu.log"}) ::unlink((dir_ + f).c_str());
    ::rmdir(dir_.c_str());
  }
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
    if (waitpid(pid_, &status, WNOHANG) == 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
    } else if (WIFEXITED(status)) {
      msg += fmt::format(" (QEMU exited with code {})", WEXITSTATUS(status));
    }
    pid_ = -1;
    msg += "; QEMU said: " + qemu_output();
  }
  throw std::runtime_error(msg);
}

void PilLink::send(const lockstep::Request& request) {
  write_all(to_fd_, &request, sizeof request);
  ++pending_;
}

void PilLink::receive_one() {
  const auto t0 = std::chrono::steady_clock::now();
  auto* p = reinterpret_cast<char*>(&last_);
  std::size_t got = 0;
  double waited_s = 0.0;
  while (got < sizeof last_) {
    const ssize_t r = ::read(from_fd_, p + got, sizeof last_ - got);
    if (r > 0) {
      got += static_cast<std::size_t>(r);
      continue;
    }
    if (r == 0 || (r < 0 && errno != EAGAIN && errno != EINTR)) {
      // r == 0: no writer any more. Before QEMU has opened its end this is normal: wait.
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        const std::string how = WIFEXITED(status) ? fmt::format("exited with code {}", WEXITSTATUS(status))
                                                  : fmt::format("was killed by signal {}", WTERMSIG(status));
        fail(fmt::format("QEMU {} with {} replies owed; QEMU said: {}", how, pending_, qemu_output()));
      }
    }
    pollfd pfd{from_fd_, POLLIN, 0};
    ::poll(&pfd, 1, 100);
    waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (waited_s > kAnswerTimeout_s) fail(fmt::format("no reply from QEMU for {:.0f} s", waited_s));
  }
  --pending_;
  wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace stewie::loads
