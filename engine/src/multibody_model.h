#pragma once
/// Private to engine/: the Bullet btMultiBody models of the serial RR arm and the five-bar, behind Eigen
/// types (Bullet headers stay in multibody_model.cpp and contact_free_world.h/.cpp, how the model drives
/// Bullet). Built once per parameter set; Step never allocates.
///   serial:  one fixed-base multibody, joints theta1 (absolute) and theta2 (relative), as in CONVENTIONS.md.
///   fivebar: two fixed-base multibodies (leg 1 at A1: l1, l3; leg 2 at A2: l2, l4) closed at E by a
///            planar btMultiBodyPoint2Point (its x and y rows), solved by the exact MLCP (Dantzig) solver.
/// Joint angles cross this interface as the CONVENTIONS.md angles (five-bar: all absolute), continuous (unwrapped).

#include <Eigen/Core>
#include <memory>

#include "kinhaptics/engine/simulation_params.h"

namespace kinhaptics::engine::internal {

/// Test hook: the number of Bullet allocations (btAlignedAlloc) since the first call, which routes Bullet's
/// allocator through a counter (malloc / free underneath, so blocks allocated before stay compatible).
long BulletAllocationCount();

/// Joint positions and rates: serial (t1, t2, -, -); five-bar (t1, t2, t3, t4) absolute [rad, rad/s].
struct MultibodyState {
  Eigen::Vector4d q = Eigen::Vector4d::Zero();
  Eigen::Vector4d q_dot = Eigen::Vector4d::Zero();
};

class MultibodyModel {
 public:
  /// Builds the world for params.linkage (params assumed valid). Allocates; call outside the servo loop.
  explicit MultibodyModel(const SimulationParams& params);
  ~MultibodyModel();
  MultibodyModel(const MultibodyModel&) = delete;
  MultibodyModel& operator=(const MultibodyModel&) = delete;

  /// Places the joints at q (the CONVENTIONS.md angles, see MultibodyState) at rest; clears forces.
  void SetState(const Eigen::Vector4d& q);
  /// Reads the joint positions and rates.
  MultibodyState State() const;
  /// One step of dt: viscous joint damping torques, the force f_E_W [N] at the tip E (of leg 1 for the
  /// five-bar), then one Bullet step. No allocation.
  void Step(const Eigen::Vector2d& f_E_W);
  /// Bullet's bare step of dt as Step takes it (without collision detection where nothing can collide),
  /// nothing added (the benchmark's baseline).
  void BareStep();
  /// Bullet's whole stepSimulation of dt, collision detection and islands included, nothing added (the
  /// benchmark's measure of what the contact-free step skips).
  void PipelineStep();
  /// Test hook: passes of Bullet's broadphase and narrowphase (overlapping pairs, pair dispatch) so far.
  long CollisionPasses() const;
  /// Test hook: when on, every step runs Bullet's whole stepSimulation, collision detection included, even
  /// where nothing can collide (off: the default, skipped where there are no obstacles).
  void SetCollisionDetectionAlways(bool on);
  /// Torque the joint stops applied on the actuated joints in the last step: impulses / dt [N*m].
  Eigen::Vector2d LimitTorque() const;
  /// Torque the Coulomb friction motors applied on the actuated joints in the last step [N*m].
  Eigen::Vector2d FrictionTorque() const;
  /// True when a stop row of an actuated joint carried an impulse in the last step.
  bool AtLimit() const;

  /// Steps in which the exact MLCP solve failed and Bullet fell back to its iterative solver.
  int SolverFallbacks() const;
  /// Kinetic energy of the links [J] (rods with the centre of mass at mid-length).
  double KineticEnergy() const;
  /// Multiplies every joint rate by s (s in [0, 1]): the kinetic energy by s^2. No allocation.
  void ScaleVelocities(double s);

  /// Benchmark hook: when on, Step accumulates the time spent in Bullet's stepSimulation (steady clock).
  void SetStepTiming(bool on);
  /// Seconds spent in stepSimulation by Step since timing was turned on [s].
  double StepSeconds() const;

  /// Test hook: locks the actuated joints with velocity motors of unbounded impulse (allocates).
  void SetHold(bool hold);
  /// Torque the held actuated joints receive from the linkage (minus the motor torque) [N*m].
  Eigen::Vector2d HoldLoad() const;

 private:
  struct World;
  std::unique_ptr<World> w_;
};

}  // namespace kinhaptics::engine::internal
