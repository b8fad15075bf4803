#include "kinhaptics/mechanisms/linkage.h"

#include <algorithm>
#include <cmath>

#include "kinhaptics/mechanisms/workspace_map.h"

namespace kinhaptics::mechanisms {
namespace {

FiveBarConfig ToConfig(const Eigen::Vector4d& q) { return {q[0], q[1], q[2], q[3]}; }
Eigen::Vector4d ToVector(const FiveBarConfig& c) { return {c.theta1, c.theta2, c.theta3, c.theta4}; }

}  // namespace

std::string_view ToString(MechanismKind k) { return k == MechanismKind::kSerial ? "serial" : "fivebar"; }

std::optional<MechanismKind> ParseMechanismKind(std::string_view s) {
  if (s == "serial") return MechanismKind::kSerial;
  if (s == "fivebar") return MechanismKind::kFiveBar;
  return std::nullopt;
}

int ModeIndex(MechanismKind k, const Mode& m) {
  return k == MechanismKind::kSerial ? SerialModeIndex(m.posture) : WorkingModeIndex(m.working);
}

bool SameMode(MechanismKind k, const Mode& a, const Mode& b) {
  if (k == MechanismKind::kSerial) return a.posture == b.posture;
  return a.working == b.working && a.assembly == b.assembly;
}

Mode TrackMode(MechanismKind k, const Eigen::Vector4d& q, const Mode& prev, double hysteresis) {
  auto track = [hysteresis](double s, int prev_sign) {
    return std::abs(s) <= hysteresis ? prev_sign : (s > 0 ? 1 : -1);
  };
  Mode m = prev;
  if (k == MechanismKind::kSerial) {
    m.posture = track(std::sin(q[1]), prev.posture);
  } else {
    m.working.s1 = track(std::sin(q[2] - q[0]), prev.working.s1);
    m.working.s2 = track(std::sin(q[3] - q[1]), prev.working.s2);
    m.assembly = track(std::sin(q[3] - q[2]), prev.assembly);
  }
  return m;
}

MechanismKind Kind(const Linkage& l) { return IsSerial(l) ? MechanismKind::kSerial : MechanismKind::kFiveBar; }

Linkage DefaultLinkage(MechanismKind k) {
  if (k == MechanismKind::kSerial) return SerialArm{};
  return FiveBar{};
}

std::optional<ParamFault> Validate(const Linkage& l) {
  return std::visit([](const auto& m) { return Validate(m); }, l);
}

const std::array<JointLimit, 2>& Limits(const Linkage& l) {
  if (const SerialArm* arm = AsSerial(l)) return arm->limits;
  return std::get_if<FiveBar>(&l)->limits;
}

std::array<JointLimit, 2>& Limits(Linkage& l) {
  if (SerialArm* arm = AsSerial(l)) return arm->limits;
  return std::get_if<FiveBar>(&l)->limits;
}

double LimitMargin(const Linkage& l) {
  if (const SerialArm* arm = AsSerial(l)) return arm->limit_margin;
  return std::get_if<FiveBar>(&l)->limit_margin;
}

double& LimitMargin(Linkage& l) {
  if (SerialArm* arm = AsSerial(l)) return arm->limit_margin;
  return std::get_if<FiveBar>(&l)->limit_margin;
}

int LinkCount(const Linkage& l) { return IsSerial(l) ? 2 : 4; }

std::array<double, 4> LinkLengths(const Linkage& l) {
  if (const SerialArm* arm = AsSerial(l)) return {arm->l1, arm->l2, 0, 0};
  const FiveBar& fb = *std::get_if<FiveBar>(&l);
  return {fb.l1, fb.l2, fb.l3, fb.l4};
}

double Reach(const Linkage& l) {
  if (const SerialArm* arm = AsSerial(l)) return arm->l1 + arm->l2;
  const FiveBar& fb = *std::get_if<FiveBar>(&l);
  return std::max(fb.l1 + fb.l3, fb.l2 + fb.l4);
}

Eigen::Vector2d EndEffectorPosition(const Linkage& l, const Eigen::Vector4d& q) {
  if (const SerialArm* arm = AsSerial(l)) return EndEffectorPosition(*arm, q.head<2>());
  return EndEffectorPosition(*std::get_if<FiveBar>(&l), ToConfig(q));
}

std::optional<Eigen::Vector4d> SolveInverse(const Linkage& l, const Eigen::Vector2d& p_WE, const Mode& mode) {
  if (const SerialArm* arm = AsSerial(l)) {
    const auto q = SolveInverse(*arm, p_WE, mode.posture);
    if (!q) return std::nullopt;
    return Eigen::Vector4d(q->x(), q->y(), 0, 0);
  }
  const auto c = SolveInverse(*std::get_if<FiveBar>(&l), p_WE, mode.working);
  if (!c) return std::nullopt;
  return ToVector(*c);
}

bool WithinLimits(const Linkage& l, const Eigen::Vector4d& q) {
  if (const SerialArm* arm = AsSerial(l)) return WithinLimits(*arm, q.head<2>());
  return WithinLimits(*std::get_if<FiveBar>(&l), ToConfig(q));
}

Definers ComputeDefiners(const Linkage& l, const Eigen::Vector4d& q) {
  if (const SerialArm* arm = AsSerial(l)) return ComputeDefiners(*arm, q.head<2>());
  return ComputeDefiners(*std::get_if<FiveBar>(&l), ToConfig(q));
}

double JointLimitIndex(const Linkage& l, const Eigen::Vector4d& q) {
  if (const SerialArm* arm = AsSerial(l)) return JointLimitIndex(*arm, q.head<2>());
  return JointLimitIndex(*std::get_if<FiveBar>(&l), ToConfig(q));
}

std::optional<Eigen::Matrix2d> Jacobian(const Linkage& l, const Eigen::Vector4d& q, double tol) {
  if (const SerialArm* arm = AsSerial(l)) return Jacobian(*arm, q.head<2>());
  return Jacobian(*std::get_if<FiveBar>(&l), ToConfig(q), tol);
}

std::optional<Eigen::Vector4d> SolveInMode(const Linkage& l, const Eigen::Vector2d& p_WE, const Mode& mode) {
  if (const SerialArm* arm = AsSerial(l)) {
    const auto q = SolveInverse(*arm, p_WE, mode.posture);
    if (!q || !WithinLimits(*arm, *q)) return std::nullopt;
    return Eigen::Vector4d(q->x(), q->y(), 0, 0);
  }
  const FiveBar& fb = *std::get_if<FiveBar>(&l);
  const auto c = SolveInverse(fb, p_WE, mode.working);
  if (!c || !WithinLimits(fb, *c) || AssemblyMode(*c) != mode.assembly) return std::nullopt;
  return ToVector(*c);
}

bool ReachableInMode(const Linkage& l, const Eigen::Vector2d& p_WE, const Mode& mode) {
  return SolveInMode(l, p_WE, mode).has_value();
}

bool ReachableInAnyMode(const Linkage& l, const Eigen::Vector2d& p_WE) {
  if (const SerialArm* arm = AsSerial(l)) {
    for (int posture : {1, -1}) {
      const auto q = SolveInverse(*arm, p_WE, posture);
      if (q && WithinLimits(*arm, *q)) return true;
    }
    return false;
  }
  const FiveBar& fb = *std::get_if<FiveBar>(&l);
  for (const WorkingMode& wm : kWorkingModes) {
    const auto c = SolveInverse(fb, p_WE, wm);
    if (c && WithinLimits(fb, *c)) return true;
  }
  return false;
}

MapBox DefaultBox(const Linkage& l) {
  return std::visit([](const auto& m) { return DefaultBox(m); }, l);
}

WorkspaceMap ComputeMap(const Linkage& l, const MapBox& box, int nx, int ny) {
  return std::visit([&](const auto& m) { return ComputeMap(m, box, nx, ny); }, l);
}

void Recompute(MapBuilder& builder, const Linkage& l, const MapBox& box, int nx, int ny, WorkspaceMap* map) {
  std::visit([&](const auto& m) { builder.Recompute(m, box, nx, ny, map); }, l);
}

}  // namespace kinhaptics::mechanisms
