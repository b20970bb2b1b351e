#include "control/fmath.h"

namespace stewie::control::fmath {
namespace {
constexpr float kHalfPi = 1.57079632679f;
// Cody-Waite split of pi/2 for range reduction: kPio2Hi is exact in float.
constexpr float kPio2Hi = 1.5703125f;
constexpr float kPio2Lo = 4.83826794897e-4f;
constexpr float kTwoOverPi = 0.636619772368f;

// Minimax polynomials on [-pi/4, pi/4] (coefficients of the Cephes single-precision kernels).
float sin_kernel(float x) {
  const float z = x * x;
  return x + x * z * (-1.6666654611e-1f + z * (8.3321608736e-3f + z * (-1.9515295891e-4f)));
}
float cos_kernel(float x) {
  const float z = x * x;
  return 1.0f - 0.5f * z + z * z * (4.166664568298827e-2f + z * (-1.388731625493765e-3f + z * 2.443315711809948e-5f));
}
// Reduces x to r in [-pi/4, pi/4] and returns the quadrant n mod 4.
int reduce(float x, float* r) {
  const float k = x * kTwoOverPi;
  const int n = static_cast<int>(k >= 0.0f ? k + 0.5f : k - 0.5f);
  const float fn = static_cast<float>(n);
  *r = (x - fn * kPio2Hi) - fn * kPio2Lo;
  return n & 3;
}
// atan on [0, 1] via a minimax polynomial after the reduction atan(x) = pi/4 + atan((x-1)/(x+1)).
float atan_unit(float x) {
  float base = 0.0f;
  if (x > 0.4142135624f) {  // tan(pi/8)
    base = 0.785398163397f;
    x = (x - 1.0f) / (x + 1.0f);
  }
  const float z = x * x;
  return base + x + x * z * (-3.33329491539e-1f + z * (1.99777106478e-1f + z * (-1.38776856032e-1f + z * 8.05374449538e-2f)));
}
}  // namespace

float sqrt(float x) { return __builtin_sqrtf(x); }
float abs(float x) { return x < 0.0f ? -x : x; }
bool is_finite(float x) { return x == x && x - x == 0.0f; }

float sin(float x) {
  float r;
  switch (reduce(x, &r)) {
    case 0: return sin_kernel(r);
    case 1: return cos_kernel(r);
    case 2: return -sin_kernel(r);
    default: return -cos_kernel(r);
  }
}

float cos(float x) {
  float r;
  switch (reduce(x, &r)) {
    case 0: return cos_kernel(r);
    case 1: return -sin_kernel(r);
    case 2: return -cos_kernel(r);
    default: return sin_kernel(r);
  }
}

float atan2(float y, float x) {
  const float ax = abs(x), ay = abs(y);
  if (ax == 0.0f && ay == 0.0f) return 0.0f;
  // First octant angle, then unfold by the signs and the swap.
  const bool swap = ay > ax;
  float a = atan_unit(swap ? ax / ay : ay / ax);
  if (swap) a = kHalfPi - a;
  if (x < 0.0f) a = kPi - a;
  return y < 0.0f ? -a : a;
}

float asin(float x) {
  x = clamp(x, -1.0f, 1.0f);
  return atan2(x, sqrt((1.0f - x) * (1.0f + x)));
}

}  // namespace stewie::control::fmath
