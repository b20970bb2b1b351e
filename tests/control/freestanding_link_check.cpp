// Linked for the Cortex-M7 with -nostdlib and --no-undefined: if anything in control/ needed
// the C or C++ library (heap, exceptions, RTTI, stdio, libm), this link would fail. It is
// built, never run.
#include "control/flight_controller.h"

namespace {
stewie::control::ControllerConfig g_config;
}

extern "C" void freestanding_entry() {
  static stewie::control::FlightController controller(g_config);
  stewie::control::ImuSample s;
  s.accel_mps2 = {0.0f, 0.0f, 9.80665f};
  s.fresh = true;
  controller.reset(s, s, 0);
  volatile float sink = controller.step(s, s, 5000).servo_angle_rad[0];
  (void)sink;
  for (;;) {
  }
}

// GCC requires a freestanding environment to provide exactly these four (GCC manual, "C
// Language Standards", freestanding): struct copies and zero-initialisation compile to them.
extern "C" {
void* memcpy(void* d, const void* s, unsigned n) {
  auto* dp = static_cast<unsigned char*>(d);
  const auto* sp = static_cast<const unsigned char*>(s);
  while (n--) *dp++ = *sp++;
  return d;
}
void* memmove(void* d, const void* s, unsigned n) {
  auto* dp = static_cast<unsigned char*>(d);
  const auto* sp = static_cast<const unsigned char*>(s);
  if (dp < sp) {
    while (n--) *dp++ = *sp++;
  } else {
    while (n--) dp[n] = sp[n];
  }
  return d;
}
void* memset(void* d, int c, unsigned n) {
  auto* dp = static_cast<unsigned char*>(d);
  while (n--) *dp++ = static_cast<unsigned char>(c);
  return d;
}
int memcmp(const void* a, const void* b, unsigned n) {
  const auto* ap = static_cast<const unsigned char*>(a);
  const auto* bp = static_cast<const unsigned char*>(b);
  for (; n; --n, ++ap, ++bp)
    if (*ap != *bp) return *ap < *bp ? -1 : 1;
  return 0;
}
}
