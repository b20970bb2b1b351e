#include "dynamics/robot.h"

namespace stewie::dynamics {

double moving_mass_kg(const Robot& robot) {
  using geometry::body_mass_properties;
  return body_mass_properties(robot.plate).mass_kg +
         kNumLegs * (body_mass_properties(robot.crank).mass_kg +
                     body_mass_properties(robot.rod).mass_kg);
}

}  // namespace stewie::dynamics
