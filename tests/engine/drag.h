#pragma once
// Shared by the engine tests: the proxy dragged along a path, the way a hand moves the device.
#include <Eigen/Core>
#include <cmath>
#include <functional>

#include "kinhaptics/engine/simulation.h"

namespace kinhaptics::engine::test {

/// Drives the proxy along path(t) [m] (velocity by central difference) for duration [s], engaged; calls
/// check (when set) with each step's input and output.
inline void Drag(Simulation& sim, const std::function<Eigen::Vector2d(double)>& path, double duration,
                 const std::function<void(const StepInput&, const StepOutput&)>& check = {}) {
  const double dt = sim.params().dt;
  const int n = static_cast<int>(std::lround(duration / dt));
  for (int i = 1; i <= n; ++i) {
    const double t = i * dt;
    StepInput in;
    in.engaged = true;
    in.p_WProxy = path(t);
    in.v_WProxy = (path(t + 0.5 * dt) - path(t - 0.5 * dt)) / dt;
    const StepOutput& out = sim.Step(in);
    if (check) check(in, out);
  }
}

}  // namespace kinhaptics::engine::test
