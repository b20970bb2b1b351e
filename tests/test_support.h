#pragma once
// Shared by the tests: the reference robot and its model, built once per test binary.

#include "dynamics/model.h"
#include "studies/robot_file.h"

namespace stewie::testing {

inline const dynamics::Robot& reference_robot() {
  static const dynamics::Robot robot = studies::load_robot(studies::reference_robot_path());
  return robot;
}

inline const dynamics::Model& reference_model() {
  static const dynamics::Model model(reference_robot());
  return model;
}

}  // namespace stewie::testing
