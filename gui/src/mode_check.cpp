// The mode check of the panels (see mode_check.h).
#include "mode_check.h"

#include <cmath>
#include <cstdio>

#include "kinhaptics/mechanisms/linkage.h"

namespace kinhaptics::gui {
namespace {

namespace mech = kinhaptics::mechanisms;

using mech::kDegPerRad;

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

std::optional<std::string> WhyModeUnreachable(const engine::SimulationParams& params, const Eigen::Vector2d& p_WE,
                                              const engine::Mode& wanted) {
  const mech::MechanismKind kind = mech::Kind(params.linkage);
  const std::string name = mech::ModeIndexText(kind, mech::ModeIndex(kind, wanted));
  char buf[256];
  const auto q = mech::SolveInverse(params.linkage, p_WE, wanted);
  if (!q) {
    std::snprintf(buf, sizeof buf, "%s has no solution at E (%.3f, %.3f) m", name.c_str(), p_WE.x(), p_WE.y());
    return std::string(buf);
  }
  const std::string lim = LimitViolation(mech::Limits(params.linkage), (*q)[0], (*q)[1]);
  if (!lim.empty()) return name + " is not reachable here: " + lim;
  // The five-bar's assembly mode is the solution's; the serial arm has none to differ.
  engine::Mode here = wanted;
  here.assembly = mech::ModeSign(std::sin((*q)[3] - (*q)[2]));
  if (!mech::SameMode(kind, here, wanted)) {
    std::snprintf(buf, sizeof buf,
                  "assembly %+d is not reachable from here without crossing a parallel singularity (%s at E is "
                  "assembly %+d)",
                  wanted.assembly, name.c_str(), here.assembly);
    return std::string(buf);
  }
  return std::nullopt;
}

std::vector<engine::Mode> ReachableModes(const engine::SimulationParams& params, const Eigen::Vector2d& p_WE) {
  std::vector<engine::Mode> out;
  const mech::MechanismKind kind = mech::Kind(params.linkage);
  for (int i = 0; i < mech::ModeCount(kind); ++i) {
    engine::Mode m = mech::ModeOfIndex(kind, i);
    const auto q = mech::SolveInverse(params.linkage, p_WE, m);
    if (!q || !LimitViolation(mech::Limits(params.linkage), (*q)[0], (*q)[1]).empty()) continue;
    m.assembly = mech::ModeSign(std::sin((*q)[3] - (*q)[2]));  // the serial arm's (0, 0) keeps Mode{}'s +1
    out.push_back(m);
  }
  return out;
}

std::string ReachableText(mech::MechanismKind kind, const std::vector<engine::Mode>& modes) {
  if (modes.empty()) return "no mode is reachable here";
  std::string out = "reachable here: ";
  for (std::size_t i = 0; i < modes.size(); ++i) {
    if (i > 0) out += "; ";
    out += mech::ModeText(kind, modes[i]);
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
