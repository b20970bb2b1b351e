#include "dynamics/plant.h"

#include "dynamics/fast_simulator.h"

namespace stewie::dynamics {

Plant::Plant(const Robot& robot) : simbody_(robot), reduced_(robot) {}

std::unique_ptr<Simulator> Plant::simulator(PlantKind kind, const SimSetup& setup) const {
  if (kind == PlantKind::kSimbody) return simbody_.simulator(setup);
  return make_fast_simulator(reduced_, setup);
}

}  // namespace stewie::dynamics
