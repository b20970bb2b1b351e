#include "tests/robustness/run_support.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace stewie::robustness {
namespace fs = std::filesystem;

namespace {
bool output_holds(const std::string& log, const std::string& text) {
  std::ifstream f(log, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str().find(text) != std::string::npos;
}
}  // namespace

Result run_stewie(const std::vector<std::string>& args, const std::string& dir, double timeout_s) {
  return run_stewie_and_signal(args, dir, 0, "", 0.0, timeout_s);
}

Result run_stewie_and_signal(const std::vector<std::string>& args, const std::string& dir, int signal,
                             const std::string& ready, double delay_s, double timeout_s) {
  const std::string log = dir + "/.run-output";
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(126);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null = ::open("/dev/null", O_RDONLY);
    if (fd < 0 || null < 0) ::_exit(126);
    ::dup2(null, 0);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::setpgid(0, 0);  // its own group: a kill at the time limit takes its children too
    std::vector<char*> argv;
    std::string bin = STEWIE_BINARY;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  Result r;
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  std::chrono::steady_clock::time_point fire{};
  bool sent = signal == 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (!sent) {
      const auto now = std::chrono::steady_clock::now();
      if (fire == std::chrono::steady_clock::time_point{} && output_holds(log, ready)) {
        fire = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(delay_s));
      }
      if (fire != std::chrono::steady_clock::time_point{} && now >= fire) {
        ::kill(pid, signal);  // stewie alone, as a terminal's Ctrl-C or a scheduler would
        sent = true;
      }
    }
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::ifstream f(log, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  r.output = ss.str();
  fs::remove(log);
  return r;
}

std::string fresh_dir(const std::string& test_name) {
  const fs::path d = fs::path(STEWIE_TEST_WORK_DIR) / test_name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

void write_text(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream f(path, std::ios::binary);
  f << text;
  if (!f) throw std::runtime_error(path + ": cannot write");
}

std::vector<std::string> tree(const std::string& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) out.push_back(fs::relative(e.path(), dir).string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string small_study(const std::string& extra, const std::string& case_name) {
  return extra + "robot: stewie\ncases:\n  - name: " + case_name +
         "\n    type: quasi_static\n    load_factor_g: [0, 0, -1]\n    payload_kg: 0.612\n";
}

}  // namespace stewie::robustness
