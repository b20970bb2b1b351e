#include "loads/analysis.h"

#include <stdexcept>

#include <atomic>
#include <csignal>

#include "loads/statics/clearance_sweep.h"

namespace stewie::loads {
namespace {
// Lock-free on every platform stewie builds for, so a signal handler may store to it.
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

class SilentProgress final : public Progress {
 public:
  void update(double) override { throw_if_stopped(); }
};
SilentProgress g_silent;
}  // namespace

void request_stop(int signal) noexcept { g_stop_signal.store(signal, std::memory_order_relaxed); }
int stop_requested() noexcept { return g_stop_signal.load(std::memory_order_relaxed); }
void throw_if_stopped() {
  if (const int s = stop_requested()) throw Interrupted{s};
}

const char* verdict_label(Verdict v) {
  switch (v) {
    case Verdict::kPass: return "pass";
    case Verdict::kFail: return "FAIL";
    default: return "ERROR";
  }
}

RunContext::RunContext(const dynamics::Plant& plant, Progress* progress)
    : plant_(plant), progress_(progress ? progress : &g_silent) {}

RunContext::~RunContext() = default;

const ClearanceChecker& RunContext::clearance() const {
  std::call_once(clearance_once_, [&] { clearance_ = std::make_unique<ClearanceChecker>(plant_.kinematics()); });
  return *clearance_;
}

std::unique_ptr<Outcome> Analysis::run_split(const RunContext&, Collective&) const {
  throw std::logic_error(std::string("case type '") + type() + "' does not split over processes");
}

}  // namespace stewie::loads
