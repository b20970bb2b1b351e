// STEWIE on the Teensy 4.1: FreeRTOS tasks at the flight application's rates.
//   sense+control 200 Hz (highest priority), servo 50 Hz, log 50 Hz (lowest).
#include <Arduino.h>
#include <arduino_freertos.h>
#include <semphr.h>

#include "firmware/app/flight_app.h"
#include "firmware/app/stewie_params.h"
#include "teensy_hal.h"

namespace {
using namespace stewie;

firmware::TeensyHal hal;
control::ControllerConfig config = [] {
  control::ControllerConfig c = firmware::stewie_controller_config();
  for (auto& s : c.servo) s.tick_us = firmware::kPwmTickUs;  // the real PWM resolution
  return c;
}();
firmware::FlightApp app(hal, config);
SemaphoreHandle_t app_mutex;

// One FreeRTOS task per rate group: run its steps under the mutex, then wait for the period.
struct RateGroup {
  void (*steps)();
  uint32_t period_us;
};

void rate_group_task(void* arg) {
  const RateGroup& group = *static_cast<const RateGroup*>(arg);
  TickType_t wake = xTaskGetTickCount();
  for (;;) {
    xSemaphoreTake(app_mutex, portMAX_DELAY);
    group.steps();
    xSemaphoreGive(app_mutex);
    vTaskDelayUntil(&wake, pdMS_TO_TICKS(group.period_us / 1000));
  }
}

const RateGroup kControl{[] { app.imu_task(); app.control_task(); }, firmware::kControlPeriodUs};
const RateGroup kServo{[] { app.servo_task(); }, firmware::kServoPeriodUs};
const RateGroup kLog{[] { app.log_task(); }, firmware::kLogPeriodUs};
}  // namespace

FLASHMEM __attribute__((noinline)) void setup() {
  hal.begin();
  app.start();
  app_mutex = xSemaphoreCreateMutex();
  xTaskCreate(rate_group_task, "control", 4096, const_cast<RateGroup*>(&kControl), 4, nullptr);
  xTaskCreate(rate_group_task, "servo", 1024, const_cast<RateGroup*>(&kServo), 3, nullptr);
  xTaskCreate(rate_group_task, "log", 2048, const_cast<RateGroup*>(&kLog), 2, nullptr);
  vTaskStartScheduler();
}

void loop() {}
