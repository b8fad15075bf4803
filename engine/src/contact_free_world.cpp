#include "contact_free_world.h"

#include <cmath>

namespace kinhaptics::engine::internal {

bool DantzigMlcp::solveMLCP(const btMatrixXu& a, const btVectorXu& b, btVectorXu& x, const btVectorXu& lo,
                            const btVectorXu& hi, const btAlignedObjectArray<int>& limit_dependency,
                            int /*num_iterations*/, bool /*use_sparsity*/) {
  const int n = b.rows();
  if (n == 0) return true;
  a_.resize(n * n);
  const btScalar* a_ptr = a.getBufferPointer();
  for (int i = 0; i < n * n; ++i) a_[i] = a_ptr[i];
  b_.resize(n);
  x_.resize(n);
  w_.resize(n);
  lo_.resize(n);
  hi_.resize(n);
  dependency_.resize(n);
  for (int i = 0; i < n; ++i) {
    b_[i] = b[i];
    x_[i] = x[i];
    w_[i] = 0;
    lo_[i] = lo[i];
    hi_[i] = hi[i];
    dependency_[i] = limit_dependency[i];
  }
  // Bullet's Dantzig solver resizes its scratch array when a variable leaves the clamped set (btLDLTRemove:
  // twice the padded row stride plus n), a path the warm-up need not take: the room is made on the first,
  // largest solve, so that no later pivot allocates.
  const int stride = (n + 3) / 4 * 4 + 4;
  if (scratch_.m_scratch.capacity() < 3 * stride) scratch_.m_scratch.reserve(3 * stride);
  if (!btSolveDantzigLCP(n, &a_[0], &x_[0], &b_[0], &w_[0], 0, &lo_[0], &hi_[0], &dependency_[0], scratch_)) {
    return false;
  }
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(x_[i])) return false;
  }
  for (int i = 0; i < n; ++i) x[i] = x_[i];
  return true;
}

void RecordingSolver::solveMultiBodyGroup(btCollisionObject** bodies, int num_bodies, btPersistentManifold** manifolds,
                                          int num_manifolds, btTypedConstraint** constraints, int num_constraints,
                                          btMultiBodyConstraint** mb_constraints, int num_mb_constraints,
                                          const btContactSolverInfo& info, btIDebugDraw* debug_drawer,
                                          btDispatcher* dispatcher) {
  if (recording_) {
    ++groups_;
    bodies_.resize(0);
    for (int i = 0; i < num_bodies; ++i) bodies_.push_back(bodies[i]);
    mb_constraints_.resize(0);
    for (int i = 0; i < num_mb_constraints; ++i) mb_constraints_.push_back(mb_constraints[i]);
    manifolds_seen_ += num_manifolds;
    constraints_seen_ += num_constraints;
  }
  btMultiBodyMLCPConstraintSolver::solveMultiBodyGroup(bodies, num_bodies, manifolds, num_manifolds, constraints,
                                                       num_constraints, mb_constraints, num_mb_constraints, info,
                                                       debug_drawer, dispatcher);
}

void RecordingSolver::SolveRecorded(const btContactSolverInfo& info, btDispatcher* dispatcher) {
  btMultiBodyMLCPConstraintSolver::solveMultiBodyGroup(
      bodies_.size() ? &bodies_[0] : nullptr, bodies_.size(), nullptr, 0, nullptr, 0,
      mb_constraints_.size() ? &mb_constraints_[0] : nullptr, mb_constraints_.size(), info, nullptr, dispatcher);
}

void ContactFreeWorld::StepWithoutCollisions(btScalar dt, bool solve) {
  btContactSolverInfo& info = getSolverInfo();
  info.m_timeStep = dt;
  // solveConstraints, first half (solveExternalForces): the unconstrained velocities. Its forwardKinematics
  // (the links' world transforms) is left out: only contacts and the colliders read those transforms; the
  // articulated-body pass, the constraints' jacobians and localPosToWorld use the joints' own cached
  // rotations and offsets, which setJointPos and stepPositionsMultiDof keep current.
  clearMultiBodyConstraintForces();
  for (int i = 0; i < m_multiBodies.size(); ++i) {
    btMultiBody* body = m_multiBodies[i];
    m_scratch_r.resize(body->getNumLinks() + 1);
    m_scratch_v.resize(body->getNumLinks() + 1);
    m_scratch_m.resize(body->getNumLinks() + 1);
    body->computeAccelerationsArticulatedBodyAlgorithmMultiDof(dt, m_scratch_r, m_scratch_v, m_scratch_m, false,
                                                               info.m_jointFeedbackInWorldSpace,
                                                               info.m_jointFeedbackInJointFrame);
    body->clearForcesAndTorques();
  }
  // Second half (the island's solve, solveInternalConstraints): the constraint impulses.
  if (solve) {
    solver_->SolveRecorded(info, getDispatcher());
    solver_->allSolved(info, nullptr);
  }
  for (int i = 0; i < m_multiBodies.size(); ++i) m_multiBodies[i]->processDeltaVeeMultiDof2();
  // integrateTransforms: the joint positions.
  for (int i = 0; i < m_multiBodies.size(); ++i) m_multiBodies[i]->stepPositionsMultiDof(dt);
}

}  // namespace kinhaptics::engine::internal
