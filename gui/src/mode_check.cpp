// The mode check of the panels (see mode_check.h).
#include "mode_check.h"

#include <cmath>
#include <cstdio>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/joint_limits.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace kinhaptics::gui {
namespace {

namespace mech = kinhaptics::mechanisms;

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

char Sign(int s) { return s > 0 ? '+' : '-'; }

// "joint 2 at 123.4 deg, beyond its limit [-90.0, 90.0] deg", or empty when both joints are within.
std::string LimitViolation(const std::array<mech::JointLimit, 2>& limits, double t1, double t2) {
  const double q[2] = {t1, t2};
  for (int j = 0; j < 2; ++j) {
    const mech::JointLimit& l = limits[static_cast<std::size_t>(j)];
    if (!l.enabled) continue;
    const double u = mech::UnwrapIntoRange(q[j], l);
    if (u < l.min || u > l.max) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "joint %d would be at %.1f deg, beyond its limit [%.1f, %.1f] deg", j + 1,
                    u * kDegPerRad, l.min * kDegPerRad, l.max * kDegPerRad);
      return buf;
    }
  }
  return {};
}

}  // namespace

std::string ModeName(bool serial, const engine::Mode& mode) {
  char buf[64];
  if (serial) {
    std::snprintf(buf, sizeof buf, "posture %+d", mode.posture);
  } else {
    std::snprintf(buf, sizeof buf, "working (%c,%c), assembly %+d", Sign(mode.working.s1), Sign(mode.working.s2),
                  mode.assembly);
  }
  return buf;
}

std::optional<std::string> WhyModeUnreachable(const engine::SimulationParams& params, const Eigen::Vector2d& p_WE,
                                              const engine::Mode& wanted) {
  char buf[256];
  if (const mech::SerialArm* arm = mech::AsSerial(params.linkage)) {
    const auto q = mech::SolveInverse(*arm, p_WE, wanted.posture);
    if (!q) {
      std::snprintf(buf, sizeof buf, "posture %+d has no solution at E (%.3f, %.3f) m", wanted.posture, p_WE.x(),
                    p_WE.y());
      return std::string(buf);
    }
    const std::string lim = LimitViolation(arm->limits, q->x(), q->y());
    if (!lim.empty()) return "posture " + std::string(wanted.posture > 0 ? "+1" : "-1") + " is not reachable here: " + lim;
    return std::nullopt;
  }
  const mech::FiveBar& fb = *mech::AsFiveBar(params.linkage);
  const auto c = mech::SolveInverse(fb, p_WE, wanted.working);
  const std::string wm = std::string("working mode (") + Sign(wanted.working.s1) + "," + Sign(wanted.working.s2) + ")";
  if (!c) {
    std::snprintf(buf, sizeof buf, "%s has no solution at E (%.3f, %.3f) m", wm.c_str(), p_WE.x(), p_WE.y());
    return std::string(buf);
  }
  const std::string lim = LimitViolation(fb.limits, c->theta1, c->theta2);
  if (!lim.empty()) return wm + " is not reachable here: " + lim;
  const int assembly = mech::AssemblyMode(*c);
  if (assembly != wanted.assembly) {
    std::snprintf(buf, sizeof buf,
                  "assembly %+d is not reachable from here without crossing a parallel singularity (%s at E is "
                  "assembly %+d)",
                  wanted.assembly, wm.c_str(), assembly);
    return std::string(buf);
  }
  return std::nullopt;
}

std::vector<engine::Mode> ReachableModes(const engine::SimulationParams& params, const Eigen::Vector2d& p_WE) {
  std::vector<engine::Mode> out;
  if (const mech::SerialArm* arm = mech::AsSerial(params.linkage)) {
    for (int posture : {1, -1}) {
      const auto q = mech::SolveInverse(*arm, p_WE, posture);
      if (!q || !LimitViolation(arm->limits, q->x(), q->y()).empty()) continue;
      engine::Mode m;
      m.posture = posture;
      out.push_back(m);
    }
    return out;
  }
  const mech::FiveBar& fb = *mech::AsFiveBar(params.linkage);
  for (const mech::WorkingMode& wm : mech::kWorkingModes) {
    const auto c = mech::SolveInverse(fb, p_WE, wm);
    if (!c || !LimitViolation(fb.limits, c->theta1, c->theta2).empty()) continue;
    engine::Mode m;
    m.working = wm;
    m.assembly = mech::AssemblyMode(*c);
    out.push_back(m);
  }
  return out;
}

std::string ReachableText(bool serial, const std::vector<engine::Mode>& modes) {
  if (modes.empty()) return "no mode is reachable here";
  std::string out = "reachable here: ";
  for (std::size_t i = 0; i < modes.size(); ++i) {
    if (i > 0) out += "; ";
    out += ModeName(serial, modes[i]);
  }
  return out;
}

std::optional<engine::Mode> ResolveFiveBarMode(const engine::SimulationParams& params, const Eigen::Vector2d& p_WE,
                                               const engine::Mode& current, const engine::Mode& wanted) {
  const std::vector<engine::Mode> reachable = ReachableModes(params, p_WE);
  if (wanted.working.s1 != 0) {
    // A working mode: with the assembly mode it has here (or the one asked for, when it is that one).
    for (const engine::Mode& m : reachable) {
      if (m.working.s1 == wanted.working.s1 && m.working.s2 == wanted.working.s2 &&
          (wanted.assembly == 0 || wanted.assembly == m.assembly)) {
        return m;
      }
    }
    return std::nullopt;
  }
  // An assembly mode: the working mode that has it here, nearest the current one.
  const engine::Mode* best = nullptr;
  int best_score = -1;
  for (const engine::Mode& m : reachable) {
    if (m.assembly != wanted.assembly) continue;
    const int score = (m.working.s1 == current.working.s1 && m.working.s2 == current.working.s2) ? 3
                      : m.working.s1 == current.working.s1                                       ? 2
                      : m.working.s2 == current.working.s2                                       ? 1
                                                                                                 : 0;
    if (score > best_score) {
      best = &m;
      best_score = score;
    }
  }
  if (best == nullptr) return std::nullopt;
  return *best;
}

}  // namespace kinhaptics::gui
