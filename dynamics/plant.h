#pragma once
// The plant: one robot's models, built once and then shared (read-only) by every case and
// thread, each of which keeps its own state (a Simulator, or a Simbody State inside a call).
//   simbody()  the closed-loop Simbody model: statics, dynamics, the reference
//   reduced()  the reduced model in the servo angles on Eigen: the fast paths

#include <memory>

#include "dynamics/reduced_model.h"
#include "dynamics/simbody_model.h"

namespace stewie::dynamics {

class Plant {
 public:
  /// Builds both models. Throws std::runtime_error when the robot cannot be assembled.
  explicit Plant(const Robot& robot);

  const Robot& robot() const { return simbody_.robot(); }
  const Kinematics& kinematics() const { return simbody_.kinematics(); }
  const SimbodyModel& simbody() const { return simbody_; }
  const ReducedModel& reduced() const { return reduced_; }

  /// A new simulator of the chosen plant, at setup's initial state.
  std::unique_ptr<Simulator> simulator(PlantKind kind, const SimSetup& setup) const;

 private:
  SimbodyModel simbody_;
  ReducedModel reduced_;
};

}  // namespace stewie::dynamics
