// QEMU mps2-an500 backend for processor in the loop: the firmware's lockstep target
// (firmware/backends/lockstep) driven by the simulator, one request per 1 ms tick. Requests
// arrive on the host file "to_target" and replies leave on "from_target" (two FIFOs in QEMU's
// working directory, made by loads/pil.cpp), through semihosting SYS_READ and SYS_WRITE called
// directly: newlib's stdio would buffer ahead and block on a pipe.
//
// Each control step is timed with SysTick: with -icount shift=0 one instruction is one
// nanosecond of virtual time and SysTick counts at 25 MHz, so a count is a fixed number of
// instructions (40), which a loop of known length measures first.
#include <stdint.h>
#include <string.h>

#include <new>

#include "firmware/backends/lockstep/lockstep.h"

namespace {
using namespace stewie::firmware;

// Semihosting (ARM DUI 0471, "Semihosting operations"): bkpt 0xAB, r0 the operation, r1 the
// argument block.
int semihost(int op, const void* args) {
  register int r0 __asm("r0") = op;
  register const void* r1 __asm("r1") = args;
  __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}
constexpr int kSysOpen = 0x01, kSysWrite = 0x05, kSysRead = 0x06, kSysWrite0 = 0x04;

int open_file(const char* name, int mode) {  // mode 0 "r", 4 "w" (binary is the same on the host)
  const uint32_t args[3] = {reinterpret_cast<uint32_t>(name), static_cast<uint32_t>(mode), strlen(name)};
  return semihost(kSysOpen, args);
}
// A pipe may deliver fewer bytes than asked: loop until all arrived. False at end of file.
bool read_all(int fd, void* buffer, uint32_t n) {
  uint8_t* p = static_cast<uint8_t*>(buffer);
  while (n > 0) {
    const uint32_t args[3] = {static_cast<uint32_t>(fd), reinterpret_cast<uint32_t>(p), n};
    const int not_read = semihost(kSysRead, args);
    if (not_read < 0 || static_cast<uint32_t>(not_read) > n) return false;
    const uint32_t got = n - static_cast<uint32_t>(not_read);
    if (got == 0) return false;
    p += got;
    n -= got;
  }
  return true;
}
bool write_all(int fd, const void* buffer, uint32_t n) {
  const uint32_t args[3] = {static_cast<uint32_t>(fd), reinterpret_cast<uint32_t>(buffer), n};
  return semihost(kSysWrite, args) == 0;
}
void say(const char* text) { semihost(kSysWrite0, text); }

// SysTick (ARMv7-M ARM, B3.3), free running with interrupts: counts since start.
volatile uint32_t& SYST_CSR = *reinterpret_cast<volatile uint32_t*>(0xE000E010u);
volatile uint32_t& SYST_RVR = *reinterpret_cast<volatile uint32_t*>(0xE000E014u);
volatile uint32_t& SYST_CVR = *reinterpret_cast<volatile uint32_t*>(0xE000E018u);
constexpr uint32_t kReload = 0x00FFFFFFu;
volatile uint32_t g_wraps = 0;

uint64_t now_counts() {
  uint32_t w, v;
  do {
    w = g_wraps;
    v = SYST_CVR;
  } while (w != g_wraps);
  return static_cast<uint64_t>(w) * (kReload + 1u) + (kReload - v);
}

__attribute__((noinline)) void known_loop(uint32_t n) {  // 2 instructions per iteration
  __asm volatile("1: subs %0, %0, #1\n bne 1b" : "+r"(n) : : "cc");
}

struct StepTimer {
  uint64_t start = 0, counts = 0;
  static void before(void* self) { static_cast<StepTimer*>(self)->start = now_counts(); }
  static void after(void* self) {
    StepTimer& t = *static_cast<StepTimer*>(self);
    t.counts += now_counts() - t.start;
  }
};

// Static storage, no heap; constructed in main and never destroyed (the run ends in exit),
// so no destructor is registered with atexit.
alignas(lockstep::Target) unsigned char g_target_storage[sizeof(lockstep::Target)];
}  // namespace

extern "C" void SysTick_Handler(void) { g_wraps = g_wraps + 1; }

int main() {
  SYST_RVR = kReload;
  SYST_CVR = 0;
  SYST_CSR = 0x7;  // processor clock, interrupt, enable
  while (SYST_CVR == 0) {
  }  // the counter loads the reload value on its first count

  const uint32_t kLoop = 1000000;
  const uint64_t c0 = now_counts();
  known_loop(kLoop);
  const uint64_t c1 = now_counts();
  if (c1 <= c0) {
    say("pil: SysTick does not count; run QEMU with -icount shift=0\n");
    return 5;
  }
  const float instructions_per_count = (2.0f * kLoop) / static_cast<float>(c1 - c0);

  const int in = open_file("to_target", 0);
  const int out = open_file("from_target", 4);
  if (in < 0 || out < 0) {
    say("pil: cannot open to_target / from_target in the working directory\n");
    return 2;
  }
  lockstep::Target& target = *new (g_target_storage) lockstep::Target();
  StepTimer timer;
  const ControlProbe probe{StepTimer::before, StepTimer::after, &timer};
  lockstep::Request request;
  lockstep::Reply reply;
  for (;;) {
    if (!read_all(in, &request, sizeof request)) return 3;  // the simulator went away
    if (request.kind == lockstep::kQuit) return 0;
    if (request.kind == lockstep::kConfigure) {
      stewie::control::ControllerConfig config;
      if (!read_all(in, &config, sizeof config)) return 3;
      target.configure(config);
    }
    timer.counts = 0;
    target.handle(request, &reply, &probe);
    reply.control_instructions =
        static_cast<uint32_t>(instructions_per_count * static_cast<float>(timer.counts) + 0.5f);
    if (!write_all(out, &reply, sizeof reply)) return 4;
  }
}
