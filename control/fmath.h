#pragma once
// Deterministic single-precision math for the controller. The C libraries of the host
// (glibc) and of the Cortex-M7 build (newlib) implement sinf, atan2f, ... differently, so the
// same controller source would round differently on the two sides. These functions use only
// +, -, *, / and sqrt, which IEEE 754 rounds identically everywhere (with contraction into
// FMA disabled at build time: -ffp-contract=off). Accuracy is stated per function and tested
// against the host's double-precision library.

#include "control/types.h"

namespace stewie::control::fmath {

/// IEEE square root (correctly rounded on both targets). Negative input gives NaN.
float sqrt(float x);
/// |error| <= 2e-7 for |x| <= 100 rad (range reduction in float beyond that loses digits).
float sin(float x);
float cos(float x);
/// |error| <= 3e-7 rad over the whole plane; atan2(0, 0) = 0.
float atan2(float y, float x);
/// asin for |x| <= 1 (clamped beyond, so rounding just past 1 cannot give NaN).
float asin(float x);
float abs(float x);
bool is_finite(float x);
inline float clamp(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }

}  // namespace stewie::control::fmath
