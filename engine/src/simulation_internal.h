#pragma once
/// Private to engine/ (tests and benchmarks only): hooks into a Simulation's Bullet model.

#include "kinhaptics/engine/simulation.h"
#include "multibody_model.h"

namespace kinhaptics::engine::internal {

struct SimulationAccess {
  static MultibodyModel* Model(Simulation& sim);
};

/// The Bullet model of a dynamic Simulation, or nullptr in the kinematic behaviour.
MultibodyModel* GetMultibodyModel(Simulation& sim);

}  // namespace kinhaptics::engine::internal
