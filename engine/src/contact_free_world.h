#pragma once
/// Private to engine/: how MultibodyModel drives Bullet. The exact Dantzig MLCP without per-solve
/// allocation, the multibody solver that records the group the world handed it, the dynamics world with a
/// step for worlds in which nothing can collide, and the collision dispatcher and broadphase that count
/// their passes (a test hook). Bullet headers stay inside engine/src.

#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyMLCPConstraintSolver.h>
#include <BulletDynamics/MLCPSolvers/btDantzigLCP.h>
#include <BulletDynamics/MLCPSolvers/btMLCPSolverInterface.h>
#include <btBulletDynamicsCommon.h>

namespace kinhaptics::engine::internal {

// Bullet's exact Dantzig MLCP solve, with every buffer a member: btDantzigSolver resizes a local array on
// each solve (an allocation per step). The buffers grow to the largest problem seen and then stay.
// A non-finite solution reports failure, so that Bullet falls back to its iterative solver for that step.
class DantzigMlcp : public btMLCPSolverInterface {
 public:
  bool solveMLCP(const btMatrixXu& a, const btVectorXu& b, btVectorXu& x, const btVectorXu& lo, const btVectorXu& hi,
                 const btAlignedObjectArray<int>& limit_dependency, int num_iterations, bool use_sparsity) override;

 private:
  btAlignedObjectArray<btScalar> a_, b_, x_, w_, lo_, hi_;
  btAlignedObjectArray<int> dependency_;
  btDantzigScratchMemory scratch_;
};

// Bullet's collision dispatcher and broadphase, counting their passes (a test hook: a step that cannot
// collide does none).
class CountingDispatcher : public btCollisionDispatcher {
 public:
  using btCollisionDispatcher::btCollisionDispatcher;
  void dispatchAllCollisionPairs(btOverlappingPairCache* pairs, const btDispatcherInfo& info,
                                 btDispatcher* dispatcher) override {
    ++passes;
    btCollisionDispatcher::dispatchAllCollisionPairs(pairs, info, dispatcher);
  }
  long passes = 0;
};

class CountingBroadphase : public btDbvtBroadphase {
 public:
  void calculateOverlappingPairs(btDispatcher* dispatcher) override {
    ++passes;
    btDbvtBroadphase::calculateOverlappingPairs(dispatcher);
  }
  long passes = 0;
};

// Bullet's multibody MLCP solver, which also keeps what the world handed it in its last solve: the
// collision objects of the island and its multibody constraints, in the world's order (sorted by island).
// A step without collision detection hands the solver exactly these again (ContactFreeWorld).
class RecordingSolver : public btMultiBodyMLCPConstraintSolver {
 public:
  using btMultiBodyMLCPConstraintSolver::btMultiBodyMLCPConstraintSolver;
  void solveMultiBodyGroup(btCollisionObject** bodies, int num_bodies, btPersistentManifold** manifolds,
                           int num_manifolds, btTypedConstraint** constraints, int num_constraints,
                           btMultiBodyConstraint** mb_constraints, int num_mb_constraints,
                           const btContactSolverInfo& info, btIDebugDraw* debug_drawer,
                           btDispatcher* dispatcher) override;
  // Records the solves of the next steps (StopRecording ends it).
  void StartRecording() {
    recording_ = true;
    groups_ = manifolds_seen_ = constraints_seen_ = 0;
  }
  // True when every recorded step solved one group without contacts or rigid-body constraints: the one
  // shape of step that the contact-free step reproduces.
  bool StopRecording(int steps) {
    recording_ = false;
    return groups_ == steps && manifolds_seen_ == 0 && constraints_seen_ == 0;
  }
  // The last recorded group, solved again (the world's own arguments, without contacts).
  void SolveRecorded(const btContactSolverInfo& info, btDispatcher* dispatcher);

 private:
  bool recording_ = false;
  int groups_ = 0, manifolds_seen_ = 0, constraints_seen_ = 0;
  btAlignedObjectArray<btCollisionObject*> bodies_;
  btAlignedObjectArray<btMultiBodyConstraint*> mb_constraints_;
};

// The multibody dynamics world with a second step for worlds in which nothing can collide (no obstacles:
// every collider has group 0 and mask 0, so the broadphase can never pair two of them). It does what
// btMultiBodyDynamicsWorld::stepSimulation(dt, 0, dt) does for fixed-base multibodies without gravity,
// rigid bodies, contacts, sleeping or joint feedback, in the same order and with the same arithmetic (the
// same Bullet calls on the same arrays), and skips what such a world does not need: the predicted
// transforms (continuous collision detection), the AABB update, broadphase and narrowphase, the
// simulation islands (one island, the same every step), the constraints' sort, and the links' and colliders'
// world transforms.
class ContactFreeWorld : public btMultiBodyDynamicsWorld {
 public:
  ContactFreeWorld(btDispatcher* dispatcher, btBroadphaseInterface* broadphase, RecordingSolver* solver,
                   btCollisionConfiguration* config)
      : btMultiBodyDynamicsWorld(dispatcher, broadphase, solver, config), solver_(solver) {}

  // solve: some constraint makes rows this step (without any, Bullet's solver changes nothing).
  void StepWithoutCollisions(btScalar dt, bool solve);

 private:
  RecordingSolver* solver_;
};

}  // namespace kinhaptics::engine::internal
