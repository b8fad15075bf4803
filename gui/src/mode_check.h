#pragma once
// Whether a posture / working / assembly mode can be taken from where the mechanism is, said before the
// command goes to the servo loop, so that the panel never shows a mode the mechanism is not in. The engine
// decides in the end (Simulation::SetMode); this is the same test in the analytic kinematics, with a reason.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "kinhaptics/engine/simulation.h"

namespace kinhaptics::gui {

/// Why `wanted` cannot be taken with E held at p_WE [m] (its base frame W), or nullopt when it can:
/// no inverse solution there, a joint beyond its limit, or (five-bar) an assembly mode that the working
/// mode's solution at E does not have, which only crossing a parallel singularity could change.
std::optional<std::string> WhyModeUnreachable(const engine::SimulationParams& params, const Eigen::Vector2d& p_WE,
                                              const engine::Mode& wanted);

/// The modes that can be taken with E held at p_WE [m]: the serial arm's postures whose solution is within
/// the limits; the five-bar's working modes whose solution is within the limits, each with the assembly
/// mode that solution has (at a given E each working mode has one assembly mode).
std::vector<engine::Mode> ReachableModes(const engine::SimulationParams& params, const Eigen::Vector2d& p_WE);
/// "reachable here: working mode (+,+), assembly +1; working mode (-,+), assembly -1" (or "posture +1"), or
/// "no mode is reachable here" when there is none: what a refusal offers instead (mechanisms::ModeText).
std::string ReachableText(mechanisms::MechanismKind kind, const std::vector<engine::Mode>& modes);
/// The five-bar mode a panel's click asks for, with E at p_WE: `wanted` with its assembly mode 0 takes the
/// assembly the working mode has there; a click on an assembly mode (working 0, 0; assembly +1 or -1) takes
/// the reachable working mode with that assembly, the current one first, then one that shares s1, then
/// s2. nullopt when nothing fits (the refusal then says what would).
std::optional<engine::Mode> ResolveFiveBarMode(const engine::SimulationParams& params, const Eigen::Vector2d& p_WE,
                                               const engine::Mode& current, const engine::Mode& wanted);

}  // namespace kinhaptics::gui
