#include "dynamics/simulator.h"

#include <cmath>

namespace stewie::dynamics {

const char* plant_name(PlantKind kind) { return kind == PlantKind::kSimbody ? "simbody" : "fast"; }

Eigen::Vector3d SimSample::specific_force_P(const Eigen::Vector3d& p_PQ_P) const {
  const Eigen::Matrix3d& R = config.plate.R_BP;
  const Eigen::Vector3d r = config.plate.p_BP_B + R * p_PQ_P;  // the point, from the base origin
  const Eigen::Vector3d s = R * p_PQ_P;                        // from the plate origin
  const Eigen::Vector3d& W = base.w_B_radps;
  // Relative acceleration of the point, then the moving base's transport terms.
  const Eigen::Vector3d v_rel = plate.v_BP_B + plate.w_BP_B.cross(s);
  const Eigen::Vector3d a_rel = plate.a_BP_B + plate.alpha_BP_B.cross(s) + plate.w_BP_B.cross(plate.w_BP_B.cross(s));
  const Eigen::Vector3d f = base.f_B_mps2 + a_rel + base.wdot_B_radps2.cross(r) + W.cross(W.cross(r)) + 2.0 * W.cross(v_rel);
  return R.transpose() * f;
}

Eigen::Vector3d SimSample::angular_velocity_P() const { return config.plate.R_BP.transpose() * plate.w_abs_B; }

ServoFrames::ServoFrames(double frame_hz, double t0_s, const Eigen::Vector3d& command_rad)
    : hz_(frame_hz), pending_(command_rad), held_(command_rad) {
  // The first boundary after t0 (the command at t0 is already held).
  next_k_ = static_cast<long>(std::floor(t0_s * frame_hz + 1e-9)) + 1;
}

bool ServoFrames::latch() {
  ++next_k_;
  const bool changed = pending_ != held_;
  held_ = pending_;
  return changed;
}

}  // namespace stewie::dynamics
