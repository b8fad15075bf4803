#pragma once
/// The coupled step: a stylus proxy sprung to the end-effector E of one linkage, in one of two behaviours.
///   kinematic: E follows the proxy through the inverse kinematics of the current posture / working mode,
///              clamped to the reachable set and the joint limits (the proxy separates at a boundary); it
///              never changes mode (a five-bar parallel singularity is a wall too). E is massless.
///   dynamic:   Bullet's btMultiBody integrates the linkage driven by the coupler force at the tip; the
///              stops are hard constraints and the modes (five-bar assembly included) are tracked.
/// The coupler force K_c (p_E - p_proxy) + B_c (v_E - v_proxy) acts on the proxy (the device); its reaction
/// acts on E. The index-scaled friction of CONVENTIONS.md is overlaid on the proxy through a FrictionProxy that
/// follows E's motion (F = -F(d) sgn(v_E) without chatter), for the configuration's active definer.
/// Fixed step dt = 1 ms, one substep, deterministic. Bullet headers stay in engine/src.

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "kinhaptics/engine/simulation_params.h"

namespace kinhaptics::engine {
namespace internal {
struct SimulationAccess;  // engine-private hooks for tests and benchmarks
}

/// Input of one step: the proxy (stylus) position and velocity in W [m, m/s], and whether the user holds
/// the end-effector (not engaged: no coupling, no force; E stays where it is).
/// force_limit is the device's force envelope for this step (haptics/force_envelope.h), in scene newtons.
/// The constraint first: while E is held at a boundary (the last step clamped E in the kinematic behaviour,
/// a dynamic joint sat on its stop, or E touched an obstacle's rim) the coupler gets the whole limit,
/// L_c = force_limit, because its reaction is what keeps the hand out of the stop; elsewhere the friction
/// keeps the share it rendered in the last step, |f_friction_prev|, and the coupler gets the rest,
/// L_c = max(0, force_limit - |f_friction_prev|). This step's friction gets at most force_limit - |f_coupler|
/// (StepOutput::friction_squeezed when that cut it), so that |f_coupler_W| + |f_friction_W| <= force_limit. A saturated
/// coupler works from the limited proxy: the spring holds at p_E + (p_proxy - p_E) min(1, L_c / (K_c |p_proxy - p_E|)),
/// its damper acts on the proxy's velocity, and the sum is limited to L_c; the linkage (dynamic) receives exactly
/// -f_coupler_W. friction_scale scales the law (the fitted c over the scene's c, haptics::FitFrictionLaw).
struct StepInput {
  Eigen::Vector2d p_WProxy = Eigen::Vector2d::Zero();
  Eigen::Vector2d v_WProxy = Eigen::Vector2d::Zero();
  bool engaged = false;
  double force_limit = std::numeric_limits<double>::infinity();  ///< [N], >= 0
  double friction_scale = 1.0;                                   ///< [-], in [0, 1]
};

/// Output of one step, the same in both behaviours.
struct StepOutput {
  double time = 0;                                 ///< simulated time [s]
  Eigen::Vector2d q = Eigen::Vector2d::Zero();     ///< actuated angles (serial t1, t2; five-bar t1, t2) [rad]
  double theta3 = 0, theta4 = 0;                   ///< five-bar passive angles [rad]
  Eigen::Vector2d p_WE = Eigen::Vector2d::Zero();  ///< end-effector position [m]
  Eigen::Vector2d v_WE = Eigen::Vector2d::Zero();  ///< end-effector velocity [m/s]
  Mode mode;                                       ///< the configuration's own mode (tracked)
  double index_j = 0;                              ///< serial |sin theta2|
  double index_a = 0, index_b = 0;                 ///< five-bar indices
  double limit_index = 0;                          ///< joint-limit index, max over the actuated joints
  mechanisms::Definers definers;                   ///< inside / outside / composed
  double definer = 1;                              ///< the active rendering mode's definer
  /// Coupler torque at the actuated joints, J^T f_E with f_E = -f_coupler_W the force on E [N*m].
  Eigen::Vector2d joint_torque = Eigen::Vector2d::Zero();
  /// Torque the stops apply to the actuated joints [N*m]: dynamic, Bullet's impulses / dt; kinematic, the
  /// part of the coupler torque that pushes a joint on a stop into it, reversed.
  Eigen::Vector2d limit_torque = Eigen::Vector2d::Zero();
  Eigen::Vector2d f_coupler_W = Eigen::Vector2d::Zero();   ///< coupler force on the proxy [N]
  Eigen::Vector2d f_friction_W = Eigen::Vector2d::Zero();  ///< friction force on the proxy [N]
  double friction_magnitude = 0;                           ///< F(d) of the (fitted) law [N]
  /// What the model asks for before the envelope: the coupler's unlimited spring force plus the friction
  /// proxy's force at F(d) [N] (equals ForceOnProxy() when nothing was limited).
  Eigen::Vector2d f_intended_W = Eigen::Vector2d::Zero();
  bool coupler_saturated = false;  ///< the coupler was limited to L_c this step
  /// The coupler was served first this step (E was held at a boundary in the last one: L_c = force_limit).
  bool constraint_first = false;
  /// The friction got less than the friction proxy's force: what the coupler left of the limit was smaller.
  bool friction_squeezed = false;
  bool friction_sliding = false;  ///< the friction proxy slid this step (not stuck, F(d) > 0)
  /// Dynamic: the links' kinetic energy after the step [J], and the work the applied coupler force did on E
  /// since the last placement, sum of f_E . (p_E after - p_E before) [J] (kinematic: both 0).
  double kinetic_energy = 0;
  double coupler_work = 0;
  double loop_gap = 0;    ///< five-bar dynamic: |E_leg1 - E_leg2| [m]
  bool at_limit = false;  ///< a joint is on a stop
  bool clamped = false;   ///< kinematic: E held back from the proxy
  /// The obstacle E (or, with collide_links, a link) touches within kObstacleContactTol, -1 when none.
  int obstacle_contact = -1;
  /// Deepest penetration of E into an obstacle, max(0, r - |p_WE - p_WC|) over the discs [m].
  double obstacle_penetration = 0;
  /// Total force for the device: f_coupler_W + f_friction_W [N].
  Eigen::Vector2d ForceOnProxy() const { return f_coupler_W + f_friction_W; }
};

/// One linkage, its behaviour, the coupler and the friction. Not thread-safe: one owner (the servo loop).
class Simulation {
 public:
  /// Throws std::invalid_argument with Validate's fault in plain words for invalid params, or when start_mode has no
  /// configuration within the stops. Starts at rest at the configuration of start_mode with the largest
  /// composed definer (farthest from singularities and stops) on a 121 x 121 grid of the actuated angles.
  explicit Simulation(const SimulationParams& params, const Mode& start_mode = {});
  /// As above, but starts at rest where E is at p_WStart in start_mode (the analytic inverse kinematics, as
  /// Reset places it), without the grid search; at the documented start pose when p_WStart is unreachable
  /// in start_mode.
  Simulation(const SimulationParams& params, const Mode& start_mode, const Eigen::Vector2d& p_WStart);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// One step of dt. Never throws, never allocates; a non-finite input is treated as not engaged.
  const StepOutput& Step(const StepInput& in);
  /// The last step's output (or the initial state).
  const StepOutput& state() const;
  const SimulationParams& params() const;

  /// Places E at p_WE in mode (at rest); false (state unchanged) when p_WE is unreachable in that mode,
  /// beyond a stop, or (five-bar) when the working mode's solution there has another assembly mode.
  bool Reset(const Eigen::Vector2d& p_WE, const Mode& mode);
  /// Places the linkage at actuated angles q (five-bar: in the given assembly mode), at rest; false (state
  /// unchanged) when q is beyond a stop, or the five-bar cannot assemble there or is on a parallel singularity.
  bool ResetJoints(const Eigen::Vector2d& q, int assembly_mode = 1);
  /// Changes the posture / working mode at the same E, at rest (five-bar: the assembly mode follows from
  /// the working mode at E; mode.assembly is ignored). False when E is unreachable in the new mode, beyond
  /// a stop or (five-bar) on a parallel singularity (state unchanged).
  bool SetMode(const Mode& mode);
  /// New parameters (sliders): rebuilds, starting from the configuration closest to the current one in the
  /// current mode (a new kind starts at the constructor's pose of the default mode). Allocates (about
  /// 0.1 ms; a new kind ~10 ms): call it between servo ticks. Returns an error text (state and params
  /// unchanged) when invalid or nothing fits.
  std::optional<std::string> SetParams(const SimulationParams& params);

 private:
  friend struct internal::SimulationAccess;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kinhaptics::engine
