#pragma once
// The fast plant: the reduced model (reduced_model.h) integrated by SUNDIALS CVODE with BDF
// and a dense Newton solver, for the stiff servo loop. State: the three servo angles and
// rates. The integrator stops exactly at every servo frame boundary (and restarts when the
// held command changes there); output times in between are interpolated by CVODE.

#include <memory>

#include "dynamics/simulator.h"

namespace stewie::dynamics {

/// A fast-plant simulator. `model` must outlive it. Throws std::invalid_argument on a bad
/// setup and std::runtime_error when CVODE cannot be set up.
std::unique_ptr<Simulator> make_fast_simulator(const ReducedModel& model, const SimSetup& setup);

}  // namespace stewie::dynamics
