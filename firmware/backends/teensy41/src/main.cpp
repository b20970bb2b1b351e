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

void control_loop(void*) {
  TickType_t wake = xTaskGetTickCount();
  for (;;) {
    xSemaphoreTake(app_mutex, portMAX_DELAY);
    app.imu_task();
    app.control_task();
    xSemaphoreGive(app_mutex);
    vTaskDelayUntil(&wake, pdMS_TO_TICKS(firmware::kControlPeriodUs / 1000));
  }
}

void servo_loop(void*) {
  TickType_t wake = xTaskGetTickCount();
  for (;;) {
    xSemaphoreTake(app_mutex, portMAX_DELAY);
    app.servo_task();
    xSemaphoreGive(app_mutex);
    vTaskDelayUntil(&wake, pdMS_TO_TICKS(firmware::kServoPeriodUs / 1000));
  }
}

void log_loop(void*) {
  TickType_t wake = xTaskGetTickCount();
  for (;;) {
    xSemaphoreTake(app_mutex, portMAX_DELAY);
    app.log_task();
    xSemaphoreGive(app_mutex);
    vTaskDelayUntil(&wake, pdMS_TO_TICKS(firmware::kLogPeriodUs / 1000));
  }
}
}  // namespace

FLASHMEM __attribute__((noinline)) void setup() {
  hal.begin();
  app.start();
  app_mutex = xSemaphoreCreateMutex();
  xTaskCreate(control_loop, "control", 4096, nullptr, 4, nullptr);
  xTaskCreate(servo_loop, "servo", 1024, nullptr, 3, nullptr);
  xTaskCreate(log_loop, "log", 2048, nullptr, 2, nullptr);
  vTaskStartScheduler();
}

void loop() {}
