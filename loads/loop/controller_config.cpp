#include "loads/loop/controller_config.h"

#include "dynamics/kinematics.h"
#include "firmware/app/stewie_params.h"

namespace stewie::loads {

control::ControllerConfig controller_config_for(const dynamics::Robot& robot, control::ErrorMode mode) {
  control::ControllerConfig c = firmware::stewie_controller_config(mode);
  const dynamics::Kinematics kin(robot);
  const dynamics::ServoSpec& s = robot.servo;
  c.geometry.z_BT_m = static_cast<float>(kin.home().p_BP_B.z());
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    const Eigen::Vector3d& b = robot.legs[i].p_PBall_P;
    c.geometry.ball_T[i] = {static_cast<float>(b.x()), static_cast<float>(b.y()), static_cast<float>(b.z())};
    c.pid[i].out_min = static_cast<float>(s.min_angle_rad);
    c.pid[i].out_max = static_cast<float>(s.max_angle_rad);
    c.pid[i].rate_limit_per_s = static_cast<float>(s.no_load_speed_radps);
    c.servo[i].neutral_us = static_cast<float>(s.pwm_neutral_us);
    c.servo[i].us_per_rad = static_cast<float>(s.us_per_rad());
    c.servo[i].min_us = static_cast<float>(s.pwm_min_us);
    c.servo[i].max_us = static_cast<float>(s.pwm_max_us);
    c.servo[i].direction = static_cast<float>(robot.legs[i].pwm_direction);
  }
  return c;
}

}  // namespace stewie::loads
