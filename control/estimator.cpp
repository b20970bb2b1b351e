#include "control/estimator.h"

#include "control/fmath.h"

namespace stewie::control {

Mat3 rotation_zyx(const Euler& e) {
  const float cz = fmath::cos(e.yaw), sz = fmath::sin(e.yaw);
  const float cy = fmath::cos(e.pitch), sy = fmath::sin(e.pitch);
  const float cx = fmath::cos(e.roll), sx = fmath::sin(e.roll);
  return Mat3{{{cz * cy, -sz * cx + cz * sy * sx, sz * sx + cz * sy * cx},
               {sz * cy, cz * cx + sz * sy * sx, -cz * sx + sz * sy * cx},
               {-sy, cy * sx, cy * cx}}};
}

void ball_positions_B(const Euler& attitude, const EstimatorGeometry& g, Vec3 out[kNumLegs]) {
  const Mat3 R = rotation_zyx(attitude);
  for (int i = 0; i < kNumLegs; ++i) {
    const Vec3 p = g.ball_T[i];
    out[i] = {R.m[0][0] * p.x + R.m[0][1] * p.y + R.m[0][2] * p.z,
              R.m[1][0] * p.x + R.m[1][1] * p.y + R.m[1][2] * p.z,
              R.m[2][0] * p.x + R.m[2][1] * p.y + R.m[2][2] * p.z + g.z_BT_m};
  }
}

void ball_heights_B(const Euler& attitude, const EstimatorGeometry& g, float z_out[kNumLegs]) {
  Vec3 p[kNumLegs];
  ball_positions_B(attitude, g, p);
  for (int i = 0; i < kNumLegs; ++i) z_out[i] = p[i].z;
}

float median3(float a, float b, float c) {
  if (a > b) {
    const float t = a;
    a = b;
    b = t;
  }
  // now a <= b
  if (c <= a) return a;
  if (c >= b) return b;
  return c;
}

}  // namespace stewie::control
