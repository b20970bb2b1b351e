// QEMU mps2-an500 backend for processor in the loop: the firmware's lockstep target
// (firmware/backends/lockstep) driven by the simulator, one request per 1 ms tick. Requests
// arrive on the host file "to_target" and replies leave on "from_target" (two FIFOs in QEMU's
// working directory, made by loads/loop/pil.cpp), through semihosting SYS_READ and SYS_WRITE called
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

// SysTick (ARMv7-M ARM, B3.3) counts down from its 24-bit reload without interrupts; a span
// is the difference of two reads modulo 2^24, exact for spans under 2^24 counts (671 million
// instructions, far above a tick's work). Reading the wrap count from an interrupt instead
// would race the reload by one count at every wrap.
volatile uint32_t& SYST_CSR = *reinterpret_cast<volatile uint32_t*>(0xE000E010u);
volatile uint32_t& SYST_RVR = *reinterpret_cast<volatile uint32_t*>(0xE000E014u);
volatile uint32_t& SYST_CVR = *reinterpret_cast<volatile uint32_t*>(0xE000E018u);
constexpr uint32_t kReload = 0x00FFFFFFu;

uint32_t counts_between(uint32_t start_cvr, uint32_t end_cvr) { return (start_cvr - end_cvr) & kReload; }

__attribute__((noinline)) void known_loop(uint32_t n) {  // 2 instructions per iteration
  __asm volatile("1: subs %0, %0, #1\n bne 1b" : "+r"(n) : : "cc");
}

struct StepTimer {
  uint32_t start_cvr = 0, counts = 0;
  static void before(void* self) { static_cast<StepTimer*>(self)->start_cvr = SYST_CVR; }
  static void after(void* self) {
    StepTimer& t = *static_cast<StepTimer*>(self);
    t.counts += counts_between(t.start_cvr, SYST_CVR);
  }
};

uint32_t instructions(float per_count, uint32_t counts) {
  const float i = per_count * static_cast<float>(counts) + 0.5f;
  return i >= 4.0e9f ? 4000000000u : static_cast<uint32_t>(i);  // never out of uint32's range
}

// Static storage, no heap; constructed in main and never destroyed (the run ends in exit),
// so no destructor is registered with atexit.
alignas(lockstep::Target) unsigned char g_target_storage[sizeof(lockstep::Target)];
}  // namespace

extern "C" void SysTick_Handler(void) {}  // in the vector table; its interrupt stays off

int main() {
  SYST_RVR = kReload;
  SYST_CVR = 0;
  SYST_CSR = 0x5;  // processor clock, enabled, no interrupt
  while (SYST_CVR == 0) {
  }  // the counter loads the reload value on its first count

  const uint32_t kLoop = 1000000;
  const uint32_t c0 = SYST_CVR;
  known_loop(kLoop);
  const uint32_t spent = counts_between(c0, SYST_CVR);
  if (spent == 0) {
    say("pil: SysTick does not count; run QEMU with -icount shift=0\n");
    return 5;
  }
  const float instructions_per_count = (2.0f * kLoop) / static_cast<float>(spent);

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
      // Refuse another protocol or configuration layout before reading what follows: the
      // reply says what this image speaks, and the image stops.
      if (request.tick_ms != lockstep::kProtocolVersion || request.time_us != sizeof(stewie::control::ControllerConfig)) {
        target.handle(request, &reply);
        write_all(out, &reply, sizeof reply);
        return 6;
      }
      stewie::control::ControllerConfig config;
      if (!read_all(in, &config, sizeof config)) return 3;
      target.configure(config);
    }
    timer.counts = 0;
    const uint32_t tick0 = SYST_CVR;
    target.handle(request, &reply, &probe);
    const uint32_t tick_counts = counts_between(tick0, SYST_CVR);
    reply.control_instructions = instructions(instructions_per_count, timer.counts);
    reply.tick_instructions = instructions(instructions_per_count, tick_counts);
    if (!write_all(out, &reply, sizeof reply)) return 4;
  }
}
