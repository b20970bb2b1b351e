// The firmware's robot parameters come from the robot file: the committed header is what the
// generator writes now, and the compiled controller configuration agrees with the robot file
// field by field; a robot that differs is caught.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "dynamics/robot_builder.h"
#include "firmware/app/stewie_params.h"
#include "studies/cli/firmware_params.h"
#include "tests/test_support.h"

namespace stewie::studies {
namespace {

std::string joined(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += s + "\n";
  return out;
}

TEST(FirmwareParams, TheCommittedHeaderIsWhatTheRobotFileGives) {
  std::ifstream in(std::string(STEWIE_SOURCE_DIR) + "/firmware/app/robot_params.h");
  ASSERT_TRUE(in);
  std::stringstream committed;
  committed << in.rdbuf();
  EXPECT_EQ(committed.str(), firmware_params_header(testing::reference_robot(), "studies/robots/stewie.yaml"))
      << "firmware/app/robot_params.h is stale: run ./stewie export-firmware-params --out firmware/app/robot_params.h";
}

TEST(FirmwareParams, TheFlightConfigurationAgreesWithTheRobotFile) {
  const auto mismatches = firmware_mismatches(testing::reference_robot(), firmware::stewie_controller_config());
  EXPECT_TRUE(mismatches.empty()) << joined(mismatches);
}

TEST(FirmwareParams, ARobotThatDiffersIsCaught) {
  const dynamics::Robot& ref = testing::reference_robot();
  const control::ControllerConfig flight = firmware::stewie_controller_config();
  // A mirrored second servo.
  const dynamics::Robot mirrored = dynamics::RobotBuilder(ref).pwm_direction({1.0, -1.0, 1.0}).build();
  std::vector<std::string> m = firmware_mismatches(mirrored, flight);
  ASSERT_EQ(m.size(), 1u) << joined(m);
  EXPECT_NE(m[0].find("leg2 PWM direction"), std::string::npos) << m[0];
  // Balls 1 mm further out: three ball positions and the home height change.
  dynamics::RadialLayout wider = ref.layout;
  wider.ball_radius_m += 0.001;
  m = firmware_mismatches(dynamics::RobotBuilder(ref).layout(wider).build(), flight);
  EXPECT_NE(joined(m).find("leg1 ball y (m)"), std::string::npos) << joined(m);
  EXPECT_NE(joined(m).find("plate home height"), std::string::npos) << joined(m);
  // A faster servo (the rate limit) and another neutral pulse.
  dynamics::ServoSpec s = ref.servo;
  s.no_load_speed_radps *= 1.5;
  s.pwm_neutral_us = 1500.0;
  m = firmware_mismatches(dynamics::RobotBuilder(ref).servo(s).build(), flight);
  EXPECT_NE(joined(m).find("speed limit"), std::string::npos) << joined(m);
  EXPECT_NE(joined(m).find("PWM neutral"), std::string::npos) << joined(m);
}

}  // namespace
}  // namespace stewie::studies
