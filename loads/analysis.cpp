#include "loads/analysis.h"

#include "loads/clearance_sweep.h"

namespace stewie::loads {
namespace {
class SilentProgress final : public Progress {
 public:
  void update(double) override {}
};
SilentProgress g_silent;
}  // namespace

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

}  // namespace stewie::loads
