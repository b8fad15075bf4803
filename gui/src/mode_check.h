#pragma once
// Whether a posture / working / assembly mode can be taken from where the mechanism is, said before the
// command goes to the servo loop, so that the panel never shows a mode the mechanism is not in. The engine
// decides in the end (Simulation::SetMode); this is the same test in the analytic kinematics, with a reason.

#include <Eigen/Core>
#include <optional>
#include <string>

#include "kinhaptics/engine/simulation.h"

namespace kinhaptics::gui {

/// "posture +1" for the serial arm; "working (+,-), assembly -1" for the five-bar.
std::string ModeName(bool serial, const engine::Mode& mode);
/// Why `wanted` cannot be taken with E held at p_WE [m] (its base frame W), or nullopt when it can:
/// no inverse solution there, a joint beyond its limit, or (five-bar) an assembly mode that the working
/// mode's solution at E does not have, which only crossing a parallel singularity could change.
std::optional<std::string> WhyModeUnreachable(const engine::SimulationParams& params, const Eigen::Vector2d& p_WE,
                                              const engine::Mode& wanted);

}  // namespace kinhaptics::gui
