#pragma once
/// The parameters of one linkage's coupled step (simulation.h): the linkage, the links' physics, the
/// behaviour, the coupler, the friction law and its rendering, the step and the obstacles, and Validate(),
/// which checks them. What the engine's parts (the kinematic clamp, the obstacles, the Bullet models) and
/// the layers above (the parameter table, the servo loop) read without the Simulation class.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/friction.h"
#include "kinhaptics/mechanisms/linkage.h"
#include "kinhaptics/mechanisms/param_fault.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace kinhaptics::engine {

/// The mechanism kind and the inverse-kinematic branch live with the linkage (mechanisms/linkage.h).
using mechanisms::MechanismKind;
using mechanisms::Mode;
using mechanisms::ParseMechanismKind;  ///< "serial" | "fivebar"
using mechanisms::ToString;

enum class Behaviour { kKinematic, kDynamic };
std::string_view ToString(Behaviour b);
std::optional<Behaviour> ParseBehaviour(std::string_view s);  ///< "kinematic" | "dynamic"

/// Inertial and dissipative properties of the links (both mechanisms read what they use).
struct LinkPhysics {
  std::array<double, 4> mass{0.05, 0.05, 0.05, 0.05};  ///< link masses [kg]: serial 1, 2; five-bar l1..l4
  double joint_damping = 0.002;  ///< dynamic: viscous damping B_j, every joint (five-bar A1 A2 B1 B2 E) [N*m*s/rad]
  double joint_friction = 0.0;   ///< dynamic: Coulomb friction, every joint (five-bar A1 A2 B1 B2 E) [N*m]
};

/// Spring-damper between the proxy and E.
struct CouplerParams {
  double stiffness = 2000.0;  ///< coupler stiffness K_c [N/m]
  double damping = 2.0;       ///< coupler damping B_c [N*s/m]
};

/// A circular obstacle in the plane of motion, in W.
struct Disc {
  Eigen::Vector2d p_WC = Eigen::Vector2d::Zero();  ///< centre [m]
  double radius = 0.0;                             ///< radius [m], > 0
};
/// Most obstacles a Simulation takes (a fixed array: params cross the servo loop's queue without allocating).
inline constexpr int kMaxObstacles = 8;
/// Distance from a rim within which E (or a link) counts as touching an obstacle [m].
inline constexpr double kObstacleContactTol = 2e-4;

/// The obstacles E (and optionally the links) cannot enter.
///   kinematic: E is held on the rim of a disc it is pulled into and slides along it; with collide_links a
///              configuration whose link segments cross a disc is refused like a joint-limit violation.
///   dynamic:   each disc is a static Bullet collision object in contact with a sphere at E (and, with
///              collide_links, with capsules along the links); frictionless, no restitution.
struct ObstacleSet {
  std::array<Disc, kMaxObstacles> discs{};
  int count = 0;               ///< discs in use, 0..kMaxObstacles
  bool collide_links = false;  ///< the links collide with the discs too (default: only E)
};

/// Everything a Simulation needs; validated by Validate().
struct SimulationParams {
  mechanisms::Linkage linkage;  ///< the serial arm (default) or the five-bar: geometry and stops
  LinkPhysics physics;
  Behaviour behaviour = Behaviour::kKinematic;
  CouplerParams coupler;
  mechanisms::FrictionLaw friction;
  mechanisms::RenderingMode rendering = mechanisms::RenderingMode::kComposed;
  double friction_stiffness = 3000.0;  ///< friction anchor stiffness K_f: FrictionProxy anchor spring [N/m]
  double dt = 1e-3;                    ///< step [s]
  ObstacleSet obstacles;               ///< none by default (a study case sets its own)
};

/// The linkage's kind (mechanisms::Kind(p.linkage)).
inline MechanismKind Kind(const SimulationParams& p) { return mechanisms::Kind(p.linkage); }

/// The first fault (which parameter, which link or joint, and why: the parameter table says it with the
/// scene's key, scenes::FaultText), or nullopt. Checks the linkage, and (dynamic) that the explicit coupler is
/// stable on the links: (K_c dt^2 + 2 B_c dt) / (m_min / 4) <= 2.
std::optional<mechanisms::ParamFault> Validate(const SimulationParams& p);

}  // namespace kinhaptics::engine
