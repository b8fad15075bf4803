#pragma once
/// One type for "a linkage": the serial RR arm or the five-bar (CONVENTIONS.md), with the mechanism kind, the
/// inverse-kinematic branch (Mode) and the kinematics both mechanisms have, as free functions over the union.
/// The questions "serial or five-bar?" that are pure kinematics are answered here, in linkage.cpp, once, the
/// way box2d's b2ComputeShapeAABB switches over its shape union in one place.
///
/// A configuration is a 4-vector of CONVENTIONS.md angles: serial (t1, t2, 0, 0); five-bar (t1, t2, t3, t4).

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/friction.h"
#include "kinhaptics/mechanisms/joint_limits.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace kinhaptics::mechanisms {

/// The two mechanisms. Their values are the indices of per-mechanism arrays (Index()).
enum class MechanismKind : std::uint8_t { kSerial, kFiveBar };
/// Both kinds, in index order.
inline constexpr std::array<MechanismKind, 2> kMechanismKinds{MechanismKind::kSerial, MechanismKind::kFiveBar};
/// 0 (serial) or 1 (five-bar).
inline constexpr int Index(MechanismKind k) { return static_cast<int>(k); }
/// "serial" | "fivebar" (the scene file's and the results' name).
std::string_view ToString(MechanismKind k);
/// "serial" | "fivebar", or nullopt.
std::optional<MechanismKind> ParseMechanismKind(std::string_view s);
/// "Serial RR arm" | "Five-bar": the mechanism's name in a title (figures, the view's labels).
std::string_view DisplayName(MechanismKind k);
/// "serial arm" | "five-bar": the mechanism's name in running text (messages, status lines, tables).
std::string_view ShortName(MechanismKind k);
/// Links with a mass: 2 (serial l1, l2) or 4 (five-bar l1, l2, l3, l4).
inline constexpr int LinkCount(MechanismKind k) { return k == MechanismKind::kSerial ? 2 : 4; }
/// The geometry's lengths by their names in the scene file: serial l1, l2; five-bar l0, l1, l2, l3, l4.
std::span<const std::string_view> LengthNames(MechanismKind k);

/// The inverse-kinematic branch: serial posture (+1 / -1), five-bar working mode and assembly mode.
struct Mode {
  int posture = 1;            ///< serial: sign sin(theta2)
  WorkingMode working{1, 1};  ///< five-bar: (sign sin(t3 - t1), sign sin(t4 - t2))
  int assembly = 1;           ///< five-bar: sign sin(t4 - t3)
  bool operator==(const Mode&) const = default;
};

/// The mode as text: "posture +1" (serial); "working mode (+,-), assembly +1" (five-bar).
std::string ModeText(MechanismKind k, const Mode& m);
/// A mode of a map or a table by its index (ModeIndex): "posture +1" or "working mode (+,-)", with `minus` as
/// the minus sign (a figure's U+2212); index < 0: "best of both postures" or "best of the 4 working modes".
std::string ModeIndexText(MechanismKind k, int index, std::string_view minus = "-");

/// The definer d of a rendering mode for this mechanism as a formula (CONVENTIONS.md, definers), in ASCII:
/// serial "index_j x (1 - limit index)", five-bar "index_a x index_b x (1 - limit index)" for composed.
std::string_view DefinerFormula(MechanismKind k, RenderingMode r);

/// Mode index of a serial posture (+1 -> 0, -1 -> 1).
inline int SerialModeIndex(int posture) { return posture >= 0 ? 0 : 1; }
/// Number of modes a map or table lists: 2 postures (serial), 4 working modes (five-bar).
inline constexpr int ModeCount(MechanismKind k) { return k == MechanismKind::kSerial ? 2 : 4; }
/// Index of a mode in maps and tables: serial SerialModeIndex(posture), five-bar WorkingModeIndex(working).
int ModeIndex(MechanismKind k, const Mode& m);
/// The mode of index i (ModeIndex's inverse): serial posture +1, -1; five-bar kWorkingModes[i]; the other
/// fields as Mode{} has them.
Mode ModeOfIndex(MechanismKind k, int i);
/// The same branch for this mechanism: serial the posture; five-bar the working and the assembly mode.
bool SameMode(MechanismKind k, const Mode& a, const Mode& b);
/// The mode of configuration q, keeping each sign of `prev` while its sine is within `hysteresis` of zero
/// (a singular configuration keeps its mode); the other mechanism's fields are kept from prev.
Mode TrackMode(MechanismKind k, const Eigen::Vector4d& q, const Mode& prev, double hysteresis);

/// A linkage: the serial arm or the five-bar, with its geometry and joint limits.
using Linkage = std::variant<SerialArm, FiveBar>;

MechanismKind Kind(const Linkage& l);
inline bool IsSerial(const Linkage& l) { return std::holds_alternative<SerialArm>(l); }
/// "serial" | "fivebar".
inline std::string_view Name(const Linkage& l) { return ToString(Kind(l)); }
/// The default geometry of a kind (SerialArm{} or FiveBar{}).
Linkage DefaultLinkage(MechanismKind k);
/// The arm or the five-bar, nullptr when the linkage is the other one.
inline const SerialArm* AsSerial(const Linkage& l) { return std::get_if<SerialArm>(&l); }
inline SerialArm* AsSerial(Linkage& l) { return std::get_if<SerialArm>(&l); }
inline const FiveBar* AsFiveBar(const Linkage& l) { return std::get_if<FiveBar>(&l); }
inline FiveBar* AsFiveBar(Linkage& l) { return std::get_if<FiveBar>(&l); }

/// The mechanism's own Validate (its faults' indices: the link of a length, the joint of a limit).
std::optional<ParamFault> Validate(const Linkage& l);
/// The stops on the actuated joints (serial theta1, theta2; five-bar theta1, theta2) [rad].
const std::array<JointLimit, 2>& Limits(const Linkage& l);
std::array<JointLimit, 2>& Limits(Linkage& l);
/// The joint-limit index's margin w [rad].
double LimitMargin(const Linkage& l);
double& LimitMargin(Linkage& l);
/// Links with a mass: 2 (serial l1, l2) or 4 (five-bar l1, l2, l3, l4).
inline int LinkCount(const Linkage& l) { return LinkCount(Kind(l)); }
/// Modes of the mechanism (ModeCount of its kind).
inline int ModeCount(const Linkage& l) { return ModeCount(Kind(l)); }
/// The moving links' lengths in that order, 0 past LinkCount [m].
std::array<double, 4> LinkLengths(const Linkage& l);
/// The geometry's lengths in LengthNames order [m]: serial l1, l2; five-bar l0, l1, l2, l3, l4.
std::span<const double> GeometryLengths(const Linkage& l);
/// Farthest E can be from a base joint: serial l1 + l2; five-bar max(l1 + l3, l2 + l4) [m].
double Reach(const Linkage& l);

/// E of configuration q [m].
Eigen::Vector2d EndEffectorPosition(const Linkage& l, const Eigen::Vector4d& q);
/// Inverse kinematics in the mode (serial posture, five-bar working mode; the assembly mode is not checked):
/// the wrapped configuration, nullopt when unreachable (joint limits are not checked here).
std::optional<Eigen::Vector4d> SolveInverse(const Linkage& l, const Eigen::Vector2d& p_WE, const Mode& mode);
/// Both actuated joints within their limits.
bool WithinLimits(const Linkage& l, const Eigen::Vector4d& q);
/// The definers (inside / outside / composed) at q.
Definers ComputeDefiners(const Linkage& l, const Eigen::Vector4d& q);
/// Max over the actuated joints of JointLimitIndex.
double JointLimitIndex(const Linkage& l, const Eigen::Vector4d& q);
/// J = dp_WE/dq over the actuated joints [m/rad]; nullopt on a five-bar parallel singularity (|det A| <= tol).
std::optional<Eigen::Matrix2d> Jacobian(const Linkage& l, const Eigen::Vector4d& q, double tol = 1e-12);

/// The linkage as legs from a base joint through an elbow to E: one (serial: the base joint, S, E) or two
/// (five-bar: A1, B1, E and A2, B2, E). Leg i's proximal link is link i, its distal link link i + legs.
struct LinkagePoints {
  std::array<Eigen::Vector2d, 2> base{Eigen::Vector2d::Zero(),
                                      Eigen::Vector2d::Zero()};  ///< base joints in W [m]:
                                                                 ///< serial the origin; five-bar A1, A2
  std::array<Eigen::Vector2d, 2> elbow{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};  ///< elbows in W [m]: serial
                                                                                           ///< S; five-bar B1, B2
  Eigen::Vector2d e = Eigen::Vector2d::Zero();  ///< E in W [m] (five-bar: from leg 1)
  int legs = 1;
};
/// A straight link from a to b in W [m].
struct LinkSegment {
  Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
};
/// The link segments of a configuration (serial: 2 = base S, S E; five-bar: 4 = A1B1, A2B2, B1E, B2E).
struct LinkSegments {
  std::array<LinkSegment, 4> s{};
  int count = 0;
};
/// The joints of configuration q in W [m].
LinkagePoints JointPoints(const Linkage& l, const Eigen::Vector4d& q);
/// The links of configuration q: proximal links first (leg order), then the distal ones.
LinkSegments Links(const Linkage& l, const Eigen::Vector4d& q);
/// A leg as an annulus about its base joint: E is within [inner, outer] of base when the leg reaches it [m].
struct LegReach {
  Eigen::Vector2d base = Eigen::Vector2d::Zero();
  double outer = 0, inner = 0;
};
LegReach LegAnnulus(const Linkage& l, int leg);
/// The number of legs (LinkagePoints::legs): 1 (serial) or 2 (five-bar).
int LegCount(const Linkage& l);

/// dp_WE/dt [m/s] for angles q and rates q_dot (serial: J q_dot; five-bar: along leg 1, from t1 and t3).
inline Eigen::Vector2d EndEffectorVelocity(const Linkage& l, const Eigen::Vector4d& q, const Eigen::Vector4d& q_dot) {
  if (const SerialArm* arm = AsSerial(l)) return Jacobian(*arm, q.head<2>()) * q_dot.head<2>();
  const FiveBar& fb = *std::get_if<FiveBar>(&l);
  // Leg 1: E = A1 + l1 u(t1) + l3 u(t3), all angles absolute.
  return Eigen::Vector2d(-fb.l1 * std::sin(q[0]) * q_dot[0] - fb.l3 * std::sin(q[2]) * q_dot[2],
                         fb.l1 * std::cos(q[0]) * q_dot[0] + fb.l3 * std::cos(q[2]) * q_dot[2]);
}

/// The links' kinetic energy [J] as uniform rods of masses `mass` (LinkLengths order), angles q and rates
/// q_dot (the angles of CONVENTIONS.md: serial theta2 relative to link 1).
inline double LinkKineticEnergy(MechanismKind k, const std::array<double, 4>& length, const std::array<double, 4>& mass,
                                const Eigen::Vector4d& q, const Eigen::Vector4d& q_dot) {
  // One uniform rod from its start point moving at v0, absolute angle a, rate omega: the centre of mass at
  // mid-length and I = m l^2 / 12 about it.
  auto rod = [](double m, double len, const Eigen::Vector2d& v0, double a, double omega) {
    const Eigen::Vector2d v_com = v0 + 0.5 * len * omega * Eigen::Vector2d(-std::sin(a), std::cos(a));
    return 0.5 * m * v_com.squaredNorm() + 0.5 * (m * len * len / 12.0) * omega * omega;
  };
  auto tip = [](double len, double a, double omega) {
    return Eigen::Vector2d(len * omega * Eigen::Vector2d(-std::sin(a), std::cos(a)));
  };
  if (k == MechanismKind::kSerial) {
    const double a2 = q[0] + q[1], w2 = q_dot[0] + q_dot[1];
    return rod(mass[0], length[0], Eigen::Vector2d::Zero(), q[0], q_dot[0]) +
           rod(mass[1], length[1], tip(length[0], q[0], q_dot[0]), a2, w2);
  }
  double e = 0;
  for (std::size_t leg = 0; leg < 2; ++leg) {
    const double a = q[leg], wa = q_dot[leg], b = q[leg + 2], wb = q_dot[leg + 2];
    e += rod(mass[leg], length[leg], Eigen::Vector2d::Zero(), a, wa) +
         rod(mass[leg + 2], length[leg + 2], tip(length[leg], a, wa), b, wb);
  }
  return e;
}

inline double LinkKineticEnergy(const Linkage& l, const std::array<double, 4>& mass, const Eigen::Vector4d& q,
                                const Eigen::Vector4d& q_dot) {
  return LinkKineticEnergy(Kind(l), LinkLengths(l), mass, q, q_dot);
}
/// The singularity indices at q: serial index_j (a = b = 0); five-bar index_a, index_b (j = 0).
struct SingularIndices {
  double j = 0, a = 0, b = 0;
};
inline SingularIndices SingularityIndices(const Linkage& l, const Eigen::Vector4d& q) {
  if (IsSerial(l)) return {SingularityIndex(q.head<2>()), 0, 0};
  const FiveBarConfig c{q[0], q[1], q[2], q[3]};
  return {0, IndexA(c), IndexB(c)};
}

/// How far the closed chain is from closing: |p_WE - E from leg 2| [m] (five-bar); 0 for the serial arm.
inline double LoopGap(const Linkage& l, const Eigen::Vector4d& q, const Eigen::Vector2d& p_WE) {
  const FiveBar* fb = AsFiveBar(l);
  if (fb == nullptr) return 0;
  const Eigen::Vector2d e2 = ElbowB2(*fb, q[1]) + fb->l4 * Eigen::Vector2d(std::cos(q[3]), std::sin(q[3]));
  return (p_WE - e2).norm();
}

/// The configuration of actuated angles q = (t1, t2) in the assembly mode (five-bar: the passive angles of
/// SolveDirect, wrapped), nullopt when it cannot assemble or its distal links are within `margin` of aligned
/// (|sin(t4 - t3)| < margin). Serial: (t1, t2, 0, 0).
std::optional<Eigen::Vector4d> Assemble(const Linkage& l, const Eigen::Vector2d& q, int assembly, double margin);
/// q lies in the assembly mode with the distal links at least `margin` from aligned
/// (assembly sin(t4 - t3) >= margin); always true for the serial arm.
bool InAssembly(const Linkage& l, const Eigen::Vector4d& q, int assembly, double margin);

/// The inverse solution in the mode that lies within the joint limits (five-bar: and has the mode's assembly
/// mode), wrapped; nullopt otherwise.
std::optional<Eigen::Vector4d> SolveInMode(const Linkage& l, const Eigen::Vector2d& p_WE, const Mode& mode);
/// p_WE is reachable in the mode within the joint limits (SolveInMode has a solution).
bool ReachableInMode(const Linkage& l, const Eigen::Vector2d& p_WE, const Mode& mode);
/// p_WE is reachable within the joint limits in some mode (any posture / working mode).
bool ReachableInAnyMode(const Linkage& l, const Eigen::Vector2d& p_WE);

}  // namespace kinhaptics::mechanisms
