// Host backend: replays an IMU sequence through the flight application, one 1 ms tick at a
// time, exactly as the QEMU backend's SysTick loop does.
//   stewie_fw_host IMU_SEQUENCE.bin OUTPUT.txt [paper|signed]
#include <stdio.h>
#include <string.h>

#include "firmware/app/flight_app.h"
#include "firmware/app/stewie_params.h"
#include "firmware/backends/replay/replay_hal.h"

int main(int argc, char** argv) {
  using namespace stewie;
  if (argc < 3) {
    fprintf(stderr, "usage: %s IMU_SEQUENCE.bin OUTPUT.txt [paper|signed]\n", argv[0]);
    return 2;
  }
  FILE* in = fopen(argv[1], "rb");
  if (!in) {
    fprintf(stderr, "%s: cannot open the IMU sequence\n", argv[1]);
    return 2;
  }
  FILE* out = fopen(argv[2], "w");
  if (!out) {
    fprintf(stderr, "%s: cannot write the output\n", argv[2]);
    return 2;
  }
  const bool paper = argc > 3 && strcmp(argv[3], "paper") == 0;
  firmware::ReplayHal hal(in, out);
  firmware::FlightApp app(hal, firmware::stewie_controller_config(paper ? control::ErrorMode::kPaper
                                                                        : control::ErrorMode::kSigned));
  hal.advance_to(0);
  app.start();
  for (uint32_t tick = 1; hal.advance_to(tick); ++tick) firmware::run_tasks_for_tick(app, tick);
  hal.write_fault_summary(app.controller().faults());
  fclose(out);
  fclose(in);
  return 0;
}
