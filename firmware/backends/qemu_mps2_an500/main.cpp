// QEMU mps2-an500 backend: a SysTick-driven rate-group scheduler runs the flight tasks at
// their rates; the IMU sequence comes in and the commands go out through semihosting files
// (imu.bin, out.txt in QEMU's working directory). It also measures the cost of a control
// step: with -icount shift=0 one SysTick count (25 MHz) is a fixed number of instructions,
// which a calibration loop of known length measures first.
#include <stdint.h>
#include <stdio.h>

#include "firmware/app/flight_app.h"
#include "firmware/app/stewie_params.h"
#include "firmware/backends/replay/replay_hal.h"

namespace {
// SysTick registers (ARMv7-M ARM, B3.3).
volatile uint32_t& SYST_CSR = *reinterpret_cast<volatile uint32_t*>(0xE000E010u);
volatile uint32_t& SYST_RVR = *reinterpret_cast<volatile uint32_t*>(0xE000E014u);
volatile uint32_t& SYST_CVR = *reinterpret_cast<volatile uint32_t*>(0xE000E018u);
constexpr uint32_t kCountsPerTick = 25000;  // 25 MHz CPU clock / 1 kHz
volatile uint32_t g_tick = 0;

// Free-running count since start: ticks * reload + position within the tick.
uint64_t now_counts() {
  uint32_t t, v;
  do {
    t = g_tick;
    v = SYST_CVR;
  } while (t != g_tick);
  return static_cast<uint64_t>(t) * kCountsPerTick + (kCountsPerTick - 1 - v);
}

// 2 instructions per iteration (subs, bne): a loop of known length.
__attribute__((noinline)) void known_loop(uint32_t n) {
  __asm volatile("1: subs %0, %0, #1\n bne 1b" : "+r"(n) : : "cc");
}
// Accumulates SysTick counts spent inside control steps.
struct StepTimer {
  uint64_t start = 0, total = 0, worst = 0;
  uint32_t steps = 0;
  static void before(void* self) { static_cast<StepTimer*>(self)->start = now_counts(); }
  static void after(void* self) {
    StepTimer& t = *static_cast<StepTimer*>(self);
    const uint64_t d = now_counts() - t.start;
    t.total += d;
    t.worst = d > t.worst ? d : t.worst;
    ++t.steps;
  }
};
}  // namespace

extern "C" void SysTick_Handler(void) { g_tick = g_tick + 1; }

int main() {
  using namespace stewie;
  SYST_RVR = kCountsPerTick - 1;
  SYST_CVR = 0;
  SYST_CSR = 0x7;  // processor clock, interrupt, enable

  // Calibrate: instructions per SysTick count.
  const uint32_t kLoop = 1000000;
  const uint64_t c0 = now_counts();
  known_loop(kLoop);
  const uint64_t c1 = now_counts();
  const double instr_per_count = (2.0 * kLoop) / static_cast<double>(c1 - c0);

  FILE* in = fopen("imu.bin", "rb");
  FILE* out = fopen("out.txt", "w");
  if (!in || !out) {
    printf("error: cannot open imu.bin or out.txt in the working directory\n");
    return 2;
  }
  firmware::ReplayHal hal(in, out);
  firmware::FlightApp app(hal, firmware::stewie_controller_config());
  hal.advance_to(0);
  app.start();

  StepTimer timer;
  const firmware::ControlProbe probe{StepTimer::before, StepTimer::after, &timer};
  uint32_t done = 0;
  const uint32_t start_tick = g_tick;
  for (bool running = true; running;) {
    while (running && done < g_tick - start_tick) {
      ++done;
      if (!hal.advance_to(done)) {
        running = false;
        break;
      }
      firmware::run_tasks_for_tick(app, done, &probe);
    }
    if (running) __asm volatile("wfi");
  }
  hal.write_fault_summary(app.controller().faults());
  fclose(out);
  fclose(in);
  const uint32_t control_steps = timer.steps;
  const double mean = control_steps ? instr_per_count * static_cast<double>(timer.total) / control_steps : 0.0;
  printf("instructions_per_count: %.3f\n", instr_per_count);
  printf("control_steps: %lu\n", (unsigned long)control_steps);
  printf("instructions_per_control_step: %lu\n", (unsigned long)(mean + 0.5));
  printf("instructions_per_control_step_max: %lu\n", (unsigned long)(instr_per_count * timer.worst + 0.5));
  return 0;
}
