#pragma once
/// The compare ghost: a second Simulation of the same linkage in the other behaviour (kinematic <-> dynamic),
/// stepped by the servo loop with the same proxy input as the main one, so that the GUI can draw where the
/// other behaviour would have E. Its force goes nowhere (the device feels the main simulation only).
/// Enable / SetParams / Sync allocate or rebuild (Bullet): the servo loop calls them when it applies a
/// command, like kSetParams. Step never allocates, blocks or throws.

#include <memory>

#include "kinhaptics/engine/simulation.h"

namespace kinhaptics::haptics {

class CompareGhost {
 public:
  CompareGhost();
  ~CompareGhost();
  CompareGhost(const CompareGhost&) = delete;
  CompareGhost& operator=(const CompareGhost&) = delete;

  /// Builds the ghost in the other behaviour of main's params, at main's configuration (allocates).
  /// False (ghost off) when the other behaviour's params do not validate.
  bool Enable(const engine::Simulation& main);
  void Disable();
  bool enabled() const { return sim_ != nullptr; }
  /// After main's params changed: the ghost follows, in the other behaviour, at main's configuration.
  /// False when it was on and the other behaviour refuses the new params (the ghost is off then).
  bool Follow(const engine::Simulation& main);
  /// Puts the ghost at main's configuration, at rest (after a reset or a mode change of main).
  void Sync(const engine::Simulation& main);
  /// One step with main's input; nullptr when off.
  const engine::StepOutput* Step(const engine::StepInput& in);

 private:
  std::unique_ptr<engine::Simulation> sim_;
};

/// The other behaviour.
engine::Behaviour Other(engine::Behaviour b);

}  // namespace kinhaptics::haptics
