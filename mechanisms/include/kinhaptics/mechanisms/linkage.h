#pragma once
/// One type for "a linkage": the serial RR arm or the five-bar (CONVENTIONS.md), with the mechanism kind, the
/// inverse-kinematic branch (Mode) and the kinematics both mechanisms have, as free functions over the union.
/// The questions "serial or five-bar?" that are pure kinematics are answered here, in linkage.cpp, once, the
/// way box2d's b2ComputeShapeAABB switches over its shape union in one place.
///
/// A configuration is a 4-vector of CONVENTIONS.md angles: serial (t1, t2, 0, 0); five-bar (t1, t2, t3, t4).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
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

/// The inverse-kinematic branch: serial posture (+1 / -1), five-bar working mode and assembly mode.
struct Mode {
  int posture = 1;         ///< serial: sign sin(theta2)
  WorkingMode working{1, 1};  ///< five-bar: (sign sin(t3 - t1), sign sin(t4 - t2))
  int assembly = 1;        ///< five-bar: sign sin(t4 - t3)
  bool operator==(const Mode&) const = default;
};

/// Mode index of a serial posture (+1 -> 0, -1 -> 1).
inline int SerialModeIndex(int posture) { return posture >= 0 ? 0 : 1; }
/// Number of modes a map or table lists: 2 postures (serial), 4 working modes (five-bar).
inline constexpr int ModeCount(MechanismKind k) { return k == MechanismKind::kSerial ? 2 : 4; }
/// Index of a mode in maps and tables: serial SerialModeIndex(posture), five-bar WorkingModeIndex(working).
int ModeIndex(MechanismKind k, const Mode& m);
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
int LinkCount(const Linkage& l);
/// The moving links' lengths in that order, 0 past LinkCount [m].
std::array<double, 4> LinkLengths(const Linkage& l);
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

/// The inverse solution in the mode that lies within the joint limits (five-bar: and has the mode's assembly
/// mode), wrapped; nullopt otherwise.
std::optional<Eigen::Vector4d> SolveInMode(const Linkage& l, const Eigen::Vector2d& p_WE, const Mode& mode);
/// p_WE is reachable in the mode within the joint limits (SolveInMode has a solution).
bool ReachableInMode(const Linkage& l, const Eigen::Vector2d& p_WE, const Mode& mode);
/// p_WE is reachable within the joint limits in some mode (any posture / working mode).
bool ReachableInAnyMode(const Linkage& l, const Eigen::Vector2d& p_WE);

}  // namespace kinhaptics::mechanisms
