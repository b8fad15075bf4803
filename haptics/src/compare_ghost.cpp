#include "kinhaptics/haptics/compare_ghost.h"

#include <stdexcept>

namespace kinhaptics::haptics {

engine::Behaviour Other(engine::Behaviour b) {
  return b == engine::Behaviour::kKinematic ? engine::Behaviour::kDynamic : engine::Behaviour::kKinematic;
}

CompareGhost::CompareGhost() = default;
CompareGhost::~CompareGhost() = default;

bool CompareGhost::Enable(const engine::Simulation& main) {
  engine::SimulationParams p = main.params();
  p.behaviour = Other(p.behaviour);
  if (engine::Validate(p)) {
    sim_.reset();
    return false;
  }
  try {
    sim_ = std::make_unique<engine::Simulation>(p, main.state().mode);
  } catch (const std::exception&) {  // no configuration in the start mode: leave the ghost off
    sim_.reset();
    return false;
  }
  Sync(main);
  return true;
}

void CompareGhost::Disable() { sim_.reset(); }

bool CompareGhost::Follow(const engine::Simulation& main) { return !sim_ || Enable(main); }

void CompareGhost::Sync(const engine::Simulation& main) {
  if (!sim_) return;
  const engine::StepOutput& s = main.state();
  if (!sim_->ResetJoints(s.q, s.mode.assembly)) sim_->Reset(s.p_WE, s.mode);
}

const engine::StepOutput* CompareGhost::Step(const engine::StepInput& in) {
  if (!sim_) return nullptr;
  return &sim_->Step(in);
}

}  // namespace kinhaptics::haptics
