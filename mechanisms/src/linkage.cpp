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

std::string_view DisplayName(MechanismKind k) { return k == MechanismKind::kSerial ? "Serial RR arm" : "Five-bar"; }

std::string_view ShortName(MechanismKind k) { return k == MechanismKind::kSerial ? "serial arm" : "five-bar"; }

std::span<const std::string_view> LengthNames(MechanismKind k) {
  static constexpr std::string_view kSerial[] = {"l1", "l2"};
  static constexpr std::string_view kFiveBar[] = {"l0", "l1", "l2", "l3", "l4"};
  if (k == MechanismKind::kSerial) return kSerial;
  return kFiveBar;
}

std::string ModeText(MechanismKind k, const Mode& m) {
  // A sign as +, - or 0 (a five-bar mode still to be resolved has a 0: the GUI's "any"). Built by appends:
  // GCC 12's -O3 sees a false overlap (-Wrestrict) in chained operator+ of short strings.
  auto sign = [](int s) { return s > 0 ? "+" : s < 0 ? "-" : "0"; };
  auto unit = [](int s) { return s > 0 ? "+1" : s < 0 ? "-1" : "0"; };
  std::string out;
  if (k == MechanismKind::kSerial) {
    out.append("posture ").append(unit(m.posture));
    return out;
  }
  out.append("working mode (").append(sign(m.working.s1)).append(",").append(sign(m.working.s2));
  out.append("), assembly ").append(unit(m.assembly));
  return out;
}

std::string ModeIndexText(MechanismKind k, int index, std::string_view minus) {
  const bool serial = k == MechanismKind::kSerial;
  if (index < 0) return serial ? "best of both postures" : "best of the 4 working modes";
  auto sign = [minus](bool plus) { return plus ? std::string_view("+") : minus; };
  std::string out;
  if (serial) {
    out.append("posture ").append(sign(index == 0)).append("1");
    return out;
  }
  const WorkingMode wm = kWorkingModes[static_cast<std::size_t>(index)];
  out.append("working mode (").append(sign(wm.s1 > 0)).append(",").append(sign(wm.s2 > 0)).append(")");
  return out;
}

int ModeIndex(MechanismKind k, const Mode& m) {
  return k == MechanismKind::kSerial ? SerialModeIndex(m.posture) : WorkingModeIndex(m.working);
}

std::string_view DefinerFormula(MechanismKind k, RenderingMode r) {
  const bool serial = k == MechanismKind::kSerial;
  switch (r) {
    case RenderingMode::kInside:
      return serial ? "index_j = |sin theta2|" : "index_a = |sin(t4 - t3)|";
    case RenderingMode::kOutside:
      return serial ? "1 - joint-limit index" : "index_b x (1 - limit index)";
    case RenderingMode::kComposed:
      return serial ? "index_j x (1 - limit index)" : "index_a x index_b x (1 - limit index)";
  }
  return "";
}

Mode ModeOfIndex(MechanismKind k, int i) {
  Mode m;
  if (k == MechanismKind::kSerial) {
    m.posture = i == 0 ? 1 : -1;
  } else {
    m.working = kWorkingModes[static_cast<std::size_t>(i)];
  }
  return m;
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

std::array<double, 4> LinkLengths(const Linkage& l) {
  if (const SerialArm* arm = AsSerial(l)) return {arm->l1, arm->l2, 0, 0};
  const FiveBar& fb = *std::get_if<FiveBar>(&l);
  return {fb.l1, fb.l2, fb.l3, fb.l4};
}

std::span<const double> GeometryLengths(const Linkage& l) {
  if (const SerialArm* arm = AsSerial(l)) return std::span<const double>(&arm->l1, 2);
  return std::span<const double>(&std::get_if<FiveBar>(&l)->l0, 5);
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

LinkagePoints JointPoints(const Linkage& l, const Eigen::Vector4d& q) {
  LinkagePoints p;
  if (const SerialArm* arm = AsSerial(l)) {
    p.elbow[0] = ElbowPosition(*arm, q.head<2>());
    p.e = EndEffectorPosition(*arm, q.head<2>());
    return p;
  }
  const FiveBar& fb = *std::get_if<FiveBar>(&l);
  p.legs = 2;
  p.base[1] = Eigen::Vector2d(fb.l0, 0);
  p.elbow = {ElbowB1(fb, q[0]), ElbowB2(fb, q[1])};
  p.e = EndEffectorPosition(fb, ToConfig(q));
  return p;
}

LinkSegments Links(const Linkage& l, const Eigen::Vector4d& q) {
  const LinkagePoints p = JointPoints(l, q);
  LinkSegments s;
  for (int i = 0; i < p.legs; ++i) {
    s.s[static_cast<std::size_t>(i)] = {p.base[static_cast<std::size_t>(i)], p.elbow[static_cast<std::size_t>(i)]};
    s.s[static_cast<std::size_t>(i + p.legs)] = {p.elbow[static_cast<std::size_t>(i)], p.e};
  }
  s.count = 2 * p.legs;
  return s;
}

LegReach LegAnnulus(const Linkage& l, int leg) {
  if (const SerialArm* arm = AsSerial(l)) return {{0, 0}, arm->l1 + arm->l2, std::abs(arm->l1 - arm->l2)};
  const FiveBar& fb = *std::get_if<FiveBar>(&l);
  if (leg == 0) return {{0, 0}, fb.l1 + fb.l3, std::abs(fb.l1 - fb.l3)};
  return {{fb.l0, 0}, fb.l2 + fb.l4, std::abs(fb.l2 - fb.l4)};
}

int LegCount(const Linkage& l) { return IsSerial(l) ? 1 : 2; }

std::optional<Eigen::Vector4d> Assemble(const Linkage& l, const Eigen::Vector2d& q, int assembly, double margin) {
  const FiveBar* fb = AsFiveBar(l);
  if (fb == nullptr) return Eigen::Vector4d(q[0], q[1], 0, 0);
  const auto c = SolveDirect(*fb, q, assembly);
  if (!c) return std::nullopt;
  const Eigen::Vector4d full(q[0], q[1], c->theta3, c->theta4);
  if (!InAssembly(l, full, assembly, margin)) return std::nullopt;
  return full;
}

bool InAssembly(const Linkage& l, const Eigen::Vector4d& q, int assembly, double margin) {
  return IsSerial(l) || assembly * std::sin(q[3] - q[2]) >= margin;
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

double CellDefiner(const WorkspaceMap& map, int mode, int k, RenderingMode rendering) {
  const ModeFields& f = map.modes[static_cast<std::size_t>(mode)];
  const auto cell = static_cast<std::size_t>(k);
  if (!f.reachable[cell]) return 0;
  const double limit_definer = 1.0 - f.limit_index[cell];
  double inside = 0, outside = 0;
  if (map.mechanism == MechanismKind::kSerial) {
    inside = f.index[cell];
    outside = limit_definer;
  } else {
    inside = f.index_a[cell];
    outside = map.index_b[cell] * limit_definer;
  }
  switch (rendering) {
    case RenderingMode::kInside:
      return inside;
    case RenderingMode::kOutside:
      return outside;
    case RenderingMode::kComposed:
      return inside * outside;
  }
  return 0;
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
