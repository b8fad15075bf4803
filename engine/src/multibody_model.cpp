#include "multibody_model.h"

#include "contact_free_world.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <BulletDynamics/Featherstone/btMultiBodyPoint2Point.h>
#include <btBulletDynamicsCommon.h>

#include <LinearMath/btAlignedAllocator.h>

#include <array>
#include <atomic>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <vector>

namespace kinhaptics::engine::internal {
namespace {

// Bullet's constraints default to a maximum impulse of 100 N*s per step; the stops and the loop closure
// must hold whatever the coupler pushes, so they get a bound far above any force a device renders.
constexpr double kUnboundedImpulse = 1e6;  // [N*s] per step, i.e. 1e9 N at 1 kHz
// btMultiBody clamps joint rates at 100 rad/s by default; a light link flicked by a stiff coupler can
// exceed that legitimately, so the clamp is moved out of the way (the coupler bounds the energy).
constexpr double kMaxJointRate = 1e4;  // [rad/s]
// Radius of the colliders that exist only so that Bullet solves the links' constraints [m].
constexpr double kColliderRadius = 1e-3;
// Inertia of a rod about its own axis is not zero in Bullet's eyes; a thin rod of this radius [m].
constexpr double kRodRadius = 2e-3;
// Obstacle contacts: a point-like capsule of this radius at E and, with collide_links, capsules of the same radius
// along the links meet each disc's sphere of radius r - kContactRadius centred in the plane (a sphere cut by z = 0 is
// the disc), so that E's centre and the links' axes are held on the rim itself [m].
constexpr double kContactRadius = 1e-3;
constexpr double kContactCapsuleLength = 1e-4;  // [m]
// Collision filter groups: the colliders that make contacts, and the obstacles.
constexpr int kLinkGroup = 1 << 6;
constexpr int kObstacleGroup = 1 << 7;
// Warm-up: every obstacle briefly becomes a sphere this large [m], so that every collider touches every
// obstacle once and Bullet's pair cache, pools and solver buffers reach their largest size before Step.
constexpr double kWarmUpRadius = 100.0;

btVector3 RodInertia(double mass, double length) {
  const double axial = 0.5 * mass * kRodRadius * kRodRadius;
  const double transverse = mass * length * length / 12.0;
  return {axial, transverse, transverse};
}

// btMultiBodyJointLimitConstraint puts the upper bound's row on its "body B" jacobian (B is the same
// multibody). Bullet 3.24's MLCP builder then finds no coupling between that row and the other constraints
// on the body (its off-diagonal term looks at body A first and stops there), so with the five-bar's loop
// closure on the same leg the upper stop is solved inexactly and creeps open under a steady push. The same
// stop with both rows on body A's jacobian is coupled correctly. With nothing left on body B the stop has no
// body B at all: otherwise every row would also get the unit-impulse response of an all-zero jacobian
// (calcAccelerationDeltasMultiDof, an articulated-body pass), which contributes exactly nothing.
class JointStop : public btMultiBodyJointLimitConstraint {
 public:
  using btMultiBodyJointLimitConstraint::btMultiBodyJointLimitConstraint;
  void finalizeMultiDof() override {
    m_bodyB = nullptr;
    allocateJacobiansMultiDof();
    for (int row = 0; row < 2; ++row) {
      for (int k = 0; k < m_jacSizeA; ++k) jacobianA(row)[k] = 0.0;
    }
    const int offset = 6 + m_bodyA->getLink(m_linkA).m_dofOffset;
    jacobianA(0)[offset] = 1.0;   // row 0: the lower bound
    jacobianA(1)[offset] = -1.0;  // row 1: the upper bound
    m_numDofsFinalized = m_jacSizeBoth;
  }
};

// The five-bar's loop closure at E: btMultiBodyPoint2Point between the two legs' tip links, made planar.
// The linkage moves in the plane z = 0 and every joint turns about z, so the pivots' z offset is constant and
// its row has an all-zero jacobian (Bullet disables such a row, it only enlarges the MLCP): two rows, x and y,
// with the normals, position errors and bounds Bullet 3.24 gives them. Their jacobians are written directly:
// a joint turning at unit rate about z moves E by z x (E - joint), with the joints' world positions taken
// from the legs' own cached transforms (localPosToWorld), so that Bullet's walk up the leg for each row
// (fillConstraintJacobianMultiDof) is not needed. fillMultiBodyConstraint does the rest as for Bullet's rows.
class LoopClosure : public btMultiBodyPoint2Point {
 public:
  // elbow_in_a, elbow_in_b: the joint of each tip link in its own frame (the pivots are its other end).
  LoopClosure(btMultiBody* body_a, int link_a, btMultiBody* body_b, int link_b, const btVector3& pivot_in_a,
              const btVector3& pivot_in_b, const btVector3& elbow_in_a, const btVector3& elbow_in_b)
      : btMultiBodyPoint2Point(body_a, link_a, body_b, link_b, pivot_in_a, pivot_in_b),
        elbow_in_a_(elbow_in_a),
        elbow_in_b_(elbow_in_b) {
    m_numRows = 2;
  }
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override {
    const btVector3 pivot_a = m_bodyA->localPosToWorld(m_linkA, m_pivotInA);
    const btVector3 pivot_b = m_bodyB->localPosToWorld(m_linkB, m_pivotInB);
    // Levers from each leg's two joints (at the base, at the elbow) to its pivot.
    const btVector3 levers_a[2] = {pivot_a - m_bodyA->getBasePos(),
                                   pivot_a - m_bodyA->localPosToWorld(m_linkA, elbow_in_a_)};
    const btVector3 levers_b[2] = {pivot_b - m_bodyB->getBasePos(),
                                   pivot_b - m_bodyB->localPosToWorld(m_linkB, elbow_in_b_)};
    const btVector3 z(0, 0, 1);
    for (int i = 0; i < 2; ++i) {
      btMultiBodySolverConstraint& row = rows.expandNonInitializing();
      row.m_orgConstraint = this;
      row.m_orgDofIndex = i;
      row.m_relpos1CrossNormal.setValue(0, 0, 0);
      row.m_contactNormal1.setValue(0, 0, 0);
      row.m_relpos2CrossNormal.setValue(0, 0, 0);
      row.m_contactNormal2.setValue(0, 0, 0);
      row.m_angularComponentA.setValue(0, 0, 0);
      row.m_angularComponentB.setValue(0, 0, 0);
      row.m_solverBodyIdA = data.m_fixedBodyId;
      row.m_solverBodyIdB = data.m_fixedBodyId;
      btVector3 normal(0, 0, 0);
      normal[i] = -1;
      // Body A's velocity along the normal, body B's against it (Bullet's sign for B); 6 base entries of a
      // fixed base, then the two joints.
      btScalar jac_a[8] = {0, 0, 0, 0, 0, 0, 0, 0}, jac_b[8] = {0, 0, 0, 0, 0, 0, 0, 0};
      for (int k = 0; k < 2; ++k) {
        jac_a[6 + k] = normal.dot(z.cross(levers_a[k]));
        jac_b[6 + k] = -normal.dot(z.cross(levers_b[k]));
      }
      const btScalar error = (pivot_a - pivot_b).dot(normal);
      fillMultiBodyConstraint(row, data, jac_a, jac_b, btVector3(0, 0, 0), normal, pivot_a, pivot_b, error, info,
                              -m_maxAppliedImpulse, m_maxAppliedImpulse);
    }
  }

 private:
  btVector3 elbow_in_a_, elbow_in_b_;
};

// Only the obstacle contacts need manifolds and collision algorithms, so Bullet's default pools of 4096 of
// each (megabytes, zeroed: tens of ms of page faults per rebuild) can be tiny: a few per collider-obstacle
// pair (a compound collider adds a child algorithm per pair).
btDefaultCollisionConstructionInfo SmallPools(int pairs) {
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = 4 + 2 * pairs;
  info.m_defaultMaxCollisionAlgorithmPoolSize = 4 + 4 * pairs;
  return info;
}

std::atomic<long> g_bullet_allocations{0};

void* CountingAlloc(size_t size) {
  g_bullet_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size);
}

void CountingFree(void* p) { std::free(p); }

}  // namespace

long BulletAllocationCount() {
  static const bool installed = [] {
    btAlignedAllocSetCustom(CountingAlloc, CountingFree);
    return true;
  }();
  (void)installed;
  return g_bullet_allocations.load(std::memory_order_relaxed);
}

struct MultibodyModel::World {
  MechanismKind kind = MechanismKind::kSerial;
  double dt = 1e-3;
  double damping = 0;   // viscous joint damping [N*m*s/rad]
  double friction = 0;  // Coulomb joint friction [N*m]
  // Five-bar: a lower bound of the inertia the joint at E opposes to a torque pair on links 3 and 4 [kg*m^2]:
  // 1 / (1 / I3 + 1 / I4) with the links' own inertias about their centres (the legs' joints and the loop
  // closure only add to it).
  double e_inertia_lower_bound = 0;
  std::array<double, 4> mass{}, length{};  // per link: serial l1, l2; five-bar l1, l2, l3, l4 [kg, m]
  bool stepped = false;                    // a step ran since the last SetState (the impulses are current)
  bool timing = false;                     // benchmark hook: time stepSimulation
  double step_seconds = 0;
  std::array<double, 2> tip_offset{};  // distance COM -> tip of the tip link(s) [m]
  btDefaultCollisionConfiguration collision_config;
  CountingDispatcher dispatcher{&collision_config};
  CountingBroadphase broadphase;
  DantzigMlcp dantzig;
  RecordingSolver solver{&dantzig};
  ContactFreeWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  // Nothing can collide (no obstacles) and the solver's group has been recorded: StepWorld skips collision
  // detection (ContactFreeWorld). Cleared whenever the constraints change, until a full step records again.
  bool contact_free = false;
  bool may_skip_collisions = false;  // no obstacles in this world
  btSphereShape collider_shape{kColliderRadius};
  // Obstacle contacts (none without obstacles): the shapes first, so that they outlive the objects.
  std::vector<std::unique_ptr<btCollisionShape>> contact_shapes;
  std::vector<std::unique_ptr<btCollisionObject>> obstacles;
  std::vector<std::unique_ptr<btMultiBody>> bodies;  // serial: 1; five-bar: leg 1, leg 2
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  std::array<JointStop*, 2> limits{};  // on the actuated joints (or nullptr)
  // Rows (lower, upper) of each stop that Bullet created in the last step: it creates a row only when the
  // joint is on or beyond the bound at the start of the step, and leaves the applied impulse of a row it
  // did not create at its old value.
  std::array<std::array<bool, 2>, 2> limit_rows{};
  std::array<btMultiBodyJointMotor*, 2> friction_motors{};  // on the actuated joints (or nullptr)
  std::array<btMultiBodyJointMotor*, 2> hold_motors{};
  explicit World(int contact_pairs) : collision_config(SmallPools(contact_pairs)) {}
  ~World() {
    for (auto& o : obstacles) world.removeCollisionObject(o.get());
    for (auto& c : constraints) world.removeMultiBodyConstraint(c.get());
    for (auto& c : colliders) world.removeCollisionObject(c.get());
    for (auto& b : bodies) world.removeMultiBody(b.get());
  }

  // (body, link) of actuated joint i.
  std::pair<btMultiBody*, int> Actuated(int i) const {
    if (kind == MechanismKind::kSerial) return {bodies[0].get(), i};
    return {bodies[i].get(), 0};
  }

  btMultiBody* AddChain(const btVector3& base, double m_a, double l_a, double m_b, double l_b) {
    auto mb = std::make_unique<btMultiBody>(2, 1.0, btVector3(1, 1, 1), /*fixedBase=*/true, /*canSleep=*/false);
    mb->setBasePos(base);
    mb->setWorldToBaseRot(btQuaternion::getIdentity());
    const btVector3 z(0, 0, 1);
    mb->setupRevolute(0, m_a, RodInertia(m_a, l_a), -1, btQuaternion::getIdentity(), z, btVector3(0, 0, 0),
                      btVector3(0.5 * l_a, 0, 0), true);
    mb->setupRevolute(1, m_b, RodInertia(m_b, l_b), 0, btQuaternion::getIdentity(), z, btVector3(0.5 * l_a, 0, 0),
                      btVector3(0.5 * l_b, 0, 0), true);
    // Bullet's hidden defaults: 0.04 linear and angular damping (a non-physical loss; damping is modelled
    // explicitly as joint torques instead) and the joint-rate clamp.
    mb->setLinearDamping(0.0);
    mb->setAngularDamping(0.0);
    mb->setMaxCoordinateVelocity(kMaxJointRate);
    mb->setHasSelfCollision(false);
    mb->finalizeMultiDof();
    world.addMultiBody(mb.get());
    // Every link gets a collider that makes no contacts (group 0, mask 0): without one, Bullet silently never
    // solves the link's constraints.
    for (int link = -1; link < 2; ++link) {
      auto col = std::make_unique<btMultiBodyLinkCollider>(mb.get(), link);
      col->setCollisionShape(&collider_shape);
      col->setCollisionFlags(col->getCollisionFlags() | btCollisionObject::CF_NO_CONTACT_RESPONSE);
      col->setActivationState(DISABLE_DEACTIVATION);
      world.addCollisionObject(col.get(), 0, 0);
      if (link < 0) {
        mb->setBaseCollider(col.get());
      } else {
        mb->getLink(link).m_collider = col.get();
      }
      colliders.push_back(std::move(col));
    }
    bodies.push_back(std::move(mb));
    return bodies.back().get();
  }

  template <typename C>
  C* AddConstraint(std::unique_ptr<C> c) {
    c->finalizeMultiDof();
    world.addMultiBodyConstraint(c.get());
    C* raw = c.get();
    constraints.push_back(std::move(c));
    return raw;
  }

  // Obstacle contacts: the discs as static spheres, E's point-like capsule on the tip link of the serial arm or of leg
  // 1, and with collide_links a capsule along every link. Each contact collider's shape is a compound in the link's
  // frame (its centre of mass, x along the link).
  void EnableContacts(const SimulationParams& p) {
    const ObstacleSet& o = p.obstacles;
    if (o.count == 0) return;
    for (int i = 0; i < o.count; ++i) {
      const Disc& d = o.discs[i];
      auto shape = std::make_unique<btSphereShape>(std::max(d.radius - kContactRadius, 0.5 * d.radius));
      auto obj = std::make_unique<btCollisionObject>();
      obj->setCollisionShape(shape.get());
      obj->setWorldTransform(btTransform(btQuaternion::getIdentity(), btVector3(d.p_WC.x(), d.p_WC.y(), 0)));
      obj->setFriction(0.0);
      obj->setRestitution(0.0);
      world.addCollisionObject(obj.get(), kObstacleGroup, kLinkGroup);
      contact_shapes.push_back(std::move(shape));
      obstacles.push_back(std::move(obj));
    }
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      for (int link = 0; link < 2; ++link) {
        const bool tip = link == 1 && b == 0;
        if (!tip && !o.collide_links) continue;
        const double len = length[link == 0 ? b : b + bodies.size()];  // leg b's proximal or distal link
        auto compound = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/false, 2);
        if (o.collide_links) {
          auto capsule = std::make_unique<btCapsuleShapeX>(kContactRadius, len);
          compound->addChildShape(btTransform::getIdentity(), capsule.get());
          contact_shapes.push_back(std::move(capsule));
        }
        if (tip) {
          // A capsule of (almost) no length, not a sphere: Bullet's sphere-sphere contact exists only while the
          // shapes overlap, so E on the rim, pushed off it by the linearised contact, would be free for a step;
          // the convex-convex (GJK) contact of a capsule also reports a nearby, not yet touching, point.
          auto point = std::make_unique<btCapsuleShapeZ>(kContactRadius, kContactCapsuleLength);
          compound->addChildShape(btTransform(btQuaternion::getIdentity(), btVector3(0.5 * len, 0, 0)), point.get());
          contact_shapes.push_back(std::move(point));
        }
        btMultiBodyLinkCollider* col = bodies[b]->getLink(link).m_collider;
        world.removeCollisionObject(col);
        col->setCollisionShape(compound.get());
        col->setCollisionFlags(col->getCollisionFlags() & ~btCollisionObject::CF_NO_CONTACT_RESPONSE);
        col->setFriction(0.0);
        col->setRestitution(0.0);
        world.addCollisionObject(col, kLinkGroup, kObstacleGroup);
        contact_shapes.push_back(std::move(compound));
      }
    }
  }

  // Warm-up hook: every obstacle's sphere the size of the world (on) or its own (off).
  void InflateObstacles(bool on, const ObstacleSet& o) {
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      auto* sphere = static_cast<btSphereShape*>(obstacles[i]->getCollisionShape());
      const double r = o.discs[i].radius;
      sphere->setUnscaledRadius(on ? kWarmUpRadius : std::max(r - kContactRadius, 0.5 * r));
      world.updateSingleAabb(obstacles[i].get());
    }
  }

  void MarkLimitRows() {
    for (int i = 0; i < 2; ++i) {
      limit_rows[i] = {false, false};
      if (!limits[i]) continue;
      auto [body, link] = Actuated(i);
      const double q = body->getJointPos(link);
      limit_rows[i] = {q - limits[i]->getLowerBound() <= 0.0, limits[i]->getUpperBound() - q <= 0.0};
    }
  }

  // One Bullet step of dt: without collision detection where nothing can collide, once a step through
  // Bullet's whole pipeline has recorded the solver's group (the same step, see ContactFreeWorld).
  void BulletStep() {
    if (contact_free) {
      // Rows this step: the loop closure's and the motors' always, a stop's while its joint is on or beyond
      // a bound (MarkLimitRows: Bullet's own test).
      const int stops = (limits[0] != nullptr) + (limits[1] != nullptr);
      bool rows = static_cast<int>(constraints.size()) > stops;
      for (const auto& r : limit_rows) rows = rows || r[0] || r[1];
      world.StepWithoutCollisions(dt, rows);
    } else if (may_skip_collisions) {
      solver.StartRecording();
      world.stepSimulation(dt, 0, dt);
      contact_free = solver.StopRecording(1);
    } else {
      world.stepSimulation(dt, 0, dt);
    }
  }

  void StepWorld() {
    MarkLimitRows();

    if (timing) {
      const auto t0 = std::chrono::steady_clock::now();
      BulletStep();
      step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } else {
      BulletStep();
    }
    stepped = true;
  }

  void Stop() {
    for (auto& b : bodies) {
      b->clearForcesAndTorques();
      b->clearVelocities();
      b->clearConstraintForces();
    }
  }
};

MultibodyModel::MultibodyModel(const SimulationParams& p)
    : w_(std::make_unique<World>(p.obstacles.count * mechanisms::LinkCount(p.linkage))) {
  World& w = *w_;
  w.kind = Kind(p);
  w.dt = p.dt;
  w.damping = p.physics.joint_damping;
  w.friction = p.physics.joint_friction;
  w.world.setGravity(btVector3(0, 0, 0));  // the plane of motion is horizontal: gravity is along the joint axes
  // Bullet's defaults, set here because the stops and the loop closure depend on them: Baumgarte ERP 0.2
  // (a stop pushed statically converges geometrically onto its bound; the issue measured the loop gap at a
  // few micrometres for ERP 0.2 to 0.8), no constraint force mixing (rigid stops).
  w.world.getSolverInfo().m_erp = 0.2;
  w.world.getSolverInfo().m_globalCfm = 0.0;
  const auto& m = p.physics.mass;
  // One chain per leg from its base joint (serial: the arm; five-bar: A1 B1 and A2 B2, closed at E below).
  const mechanisms::LinkagePoints joints = mechanisms::JointPoints(p.linkage, Eigen::Vector4d::Zero());
  const auto legs = static_cast<std::size_t>(joints.legs);
  w.length = mechanisms::LinkLengths(p.linkage);
  std::array<btMultiBody*, 2> chains{};
  for (std::size_t i = 0; i < legs; ++i) {
    const Eigen::Vector2d& base = joints.base[i];
    chains[i] = w.AddChain(btVector3(base.x(), base.y(), 0), m[i], w.length[i], m[i + legs], w.length[i + legs]);
    w.mass[i] = m[i];
    w.mass[i + legs] = m[i + legs];
  }
  w.tip_offset = {0.5 * w.length[legs], 0.5 * w.length[2 * legs - 1]};
  const std::array<mechanisms::JointLimit, 2>& limits = mechanisms::Limits(p.linkage);
  if (const mechanisms::FiveBar* fb = mechanisms::AsFiveBar(p.linkage)) {
    auto loop = std::make_unique<LoopClosure>(chains[0], 1, chains[1], 1, btVector3(0.5 * fb->l3, 0, 0),
                                              btVector3(0.5 * fb->l4, 0, 0), btVector3(-0.5 * fb->l3, 0, 0),
                                              btVector3(-0.5 * fb->l4, 0, 0));
    loop->setMaxAppliedImpulse(kUnboundedImpulse);
    w.AddConstraint(std::move(loop));
    const double i3 = m[2] * fb->l3 * fb->l3 / 12.0, i4 = m[3] * fb->l4 * fb->l4 / 12.0;
    w.e_inertia_lower_bound = 1.0 / (1.0 / i3 + 1.0 / i4);
  }
  for (int i = 0; i < 2; ++i) {
    auto [body, link] = w.Actuated(i);
    if (limits[i].enabled) {
      auto c = std::make_unique<JointStop>(body, link, limits[i].min, limits[i].max);
      c->setMaxAppliedImpulse(kUnboundedImpulse);
      w.limits[i] = w.AddConstraint(std::move(c));
    }
  }
  // Coulomb joint friction: a velocity motor towards rest whose impulse is bounded by friction * dt, on
  // every Featherstone joint (the five-bar's passive joints too; the joint at E, which joins the two legs'
  // multibodies, gets a torque pair in Step instead).
  if (p.physics.joint_friction > 0.0) {
    for (auto& b : w.bodies) {
      for (int link = 0; link < 2; ++link) {
        auto c = std::make_unique<btMultiBodyJointMotor>(b.get(), link, 0.0, p.physics.joint_friction * p.dt);
        btMultiBodyJointMotor* motor = w.AddConstraint(std::move(c));
        for (int i = 0; i < 2; ++i) {
          if (w.Actuated(i) == std::pair<btMultiBody*, int>{b.get(), link}) w.friction_motors[i] = motor;
        }
      }
    }
  }
  w.EnableContacts(p);
  w.may_skip_collisions = p.obstacles.count == 0;
  // Warm-up: Bullet's solver buffers grow to the largest problem they have seen. One step with every stop
  // engaged (one row each), every motor and every collider in contact with every obstacle sizes them all, so
  // that Step never allocates later.
  w.InflateObstacles(true, p.obstacles);
  for (int i = 0; i < 2; ++i) {
    if (!w.limits[i]) continue;
    auto [body, link] = w.Actuated(i);
    body->setJointPos(link, limits[i].max + 0.01);
  }
  w.world.forwardKinematics();
  for (int k = 0; k < 2; ++k) w.StepWorld();
  w.InflateObstacles(false, p.obstacles);
  SetState(Eigen::Vector4d::Zero());
  w.world.performDiscreteCollisionDetection();
  if (p.obstacles.count > 0) {
    // The inflated discs' contacts leave state in the solver (the MLCP's last solution, the pair cache)
    // that pushed the five-bar's E 1.4 mm on the first step after a reset: one quiet step at rest with the
    // discs at their own size, then the rest state again.
    w.StepWorld();
    SetState(Eigen::Vector4d::Zero());
    w.world.performDiscreteCollisionDetection();
  }
}

MultibodyModel::~MultibodyModel() = default;

void MultibodyModel::SetState(const Eigen::Vector4d& q) {
  World& w = *w_;
  if (w.kind == MechanismKind::kSerial) {
    w.bodies[0]->setJointPos(0, q[0]);
    w.bodies[0]->setJointPos(1, q[1]);
  } else {
    w.bodies[0]->setJointPos(0, q[0]);
    w.bodies[0]->setJointPos(1, q[2] - q[0]);
    w.bodies[1]->setJointPos(0, q[1]);
    w.bodies[1]->setJointPos(1, q[3] - q[1]);
  }
  w.Stop();
  // Contact points belong to the old pose (and after the warm-up to the inflated obstacles): without this a
  // stale, deep contact would push the linkage on the first step.
  for (int i = 0; i < w.dispatcher.getNumManifolds(); ++i) w.dispatcher.getManifoldByIndexInternal(i)->clearManifold();
  w.stepped = false;  // the constraints' impulses belong to a step before this state
  // Brings the link transforms and colliders up to date with the new joint positions.
  w.world.forwardKinematics();
}

MultibodyState MultibodyModel::State() const {
  const World& w = *w_;
  MultibodyState s;
  if (w.kind == MechanismKind::kSerial) {
    const btMultiBody& b = *w.bodies[0];
    s.q << b.getJointPos(0), b.getJointPos(1), 0, 0;
    s.q_dot << b.getJointVel(0), b.getJointVel(1), 0, 0;
  } else {
    const btMultiBody& l1 = *w.bodies[0];
    const btMultiBody& l2 = *w.bodies[1];
    s.q << l1.getJointPos(0), l2.getJointPos(0), l1.getJointPos(0) + l1.getJointPos(1),
        l2.getJointPos(0) + l2.getJointPos(1);
    s.q_dot << l1.getJointVel(0), l2.getJointVel(0), l1.getJointVel(0) + l1.getJointVel(1),
        l2.getJointVel(0) + l2.getJointVel(1);
  }
  return s;
}

void MultibodyModel::Step(const Eigen::Vector2d& f_E_W) {
  World& w = *w_;
  const double c = w.damping;
  for (auto& b : w.bodies) {
    for (int link = 0; link < 2; ++link) b->addJointTorque(link, -c * b->getJointVel(link));
  }
  btMultiBody& tip_body = *w.bodies[0];
  const double a = tip_body.getJointPos(0) + tip_body.getJointPos(1);  // absolute angle of the tip link
  if (w.kind == MechanismKind::kFiveBar) {
    // The joint at E joins two multibodies: its damping and friction are a pair of opposite link torques.
    // Friction: Coulomb, F sgn(rate), but never more than stops the relative rotation within this step
    // (I |rate| / dt with a lower bound of the inertia), so that it cannot reverse the rate and chatter.
    btMultiBody& other = *w.bodies[1];
    const double rate = other.getJointVel(0) + other.getJointVel(1) - tip_body.getJointVel(0) - tip_body.getJointVel(1);
    double tau = c * rate;
    if (w.friction > 0.0) {
      tau += std::copysign(std::min(w.friction, w.e_inertia_lower_bound * std::abs(rate) / w.dt), rate);
    }
    tip_body.addLinkTorque(1, btVector3(0, 0, tau));
    other.addLinkTorque(1, btVector3(0, 0, -tau));
  }
  // The coupler force acts at the tip, not at the centre of mass: a force at the COM plus its moment.
  const double rx = w.tip_offset[0] * std::cos(a), ry = w.tip_offset[0] * std::sin(a);
  tip_body.addLinkForce(1, btVector3(f_E_W.x(), f_E_W.y(), 0));
  tip_body.addLinkTorque(1, btVector3(0, 0, rx * f_E_W.y() - ry * f_E_W.x()));
  w.StepWorld();
}

void MultibodyModel::BareStep() { w_->BulletStep(); }

void MultibodyModel::PipelineStep() { w_->world.stepSimulation(w_->dt, 0, w_->dt); }

long MultibodyModel::CollisionPasses() const { return w_->dispatcher.passes + w_->broadphase.passes; }

void MultibodyModel::SetCollisionDetectionAlways(bool on) {
  w_->may_skip_collisions = !on && w_->obstacles.empty();
  w_->contact_free = false;
}

Eigen::Vector2d MultibodyModel::LimitTorque() const {
  Eigen::Vector2d tau = Eigen::Vector2d::Zero();
  if (!w_->stepped) return tau;
  for (int i = 0; i < 2; ++i) {
    // Row 0 pushes the joint up from the lower stop, row 1 down from the upper stop.
    auto* c = w_->limits[i];
    if (!c) continue;
    const auto& rows = w_->limit_rows[i];
    tau[i] = ((rows[0] ? c->getAppliedImpulse(0) : 0.0) - (rows[1] ? c->getAppliedImpulse(1) : 0.0)) / w_->dt;
  }
  return tau;
}

Eigen::Vector2d MultibodyModel::FrictionTorque() const {
  Eigen::Vector2d tau = Eigen::Vector2d::Zero();
  if (!w_->stepped) return tau;
  for (int i = 0; i < 2; ++i) {
    if (auto* c = w_->friction_motors[i]) tau[i] = c->getAppliedImpulse(0) / w_->dt;
  }
  return tau;
}

bool MultibodyModel::AtLimit() const {
  if (!w_->stepped) return false;
  for (const auto& rows : w_->limit_rows) {
    if (rows[0] || rows[1]) return true;
  }
  return false;
}

void MultibodyModel::SetStepTiming(bool on) {
  w_->timing = on;
  w_->step_seconds = 0;
}

double MultibodyModel::StepSeconds() const { return w_->step_seconds; }

void MultibodyModel::ScaleVelocities(double s) {
  for (auto& b : w_->bodies) {
    for (int j = 0; j < b->getNumLinks(); ++j) b->setJointVel(j, b->getJointVel(j) * s);
  }
}

int MultibodyModel::SolverFallbacks() const { return w_->solver.getNumFallbacks(); }

double MultibodyModel::KineticEnergy() const {
  const MultibodyState s = State();
  return mechanisms::LinkKineticEnergy(w_->kind, w_->length, w_->mass, s.q, s.q_dot);
}

void MultibodyModel::SetHold(bool hold) {
  World& w = *w_;
  w.contact_free = false;  // the solver's group changes: the next step records it again
  for (int i = 0; i < 2; ++i) {
    if (hold && !w.hold_motors[i]) {
      auto [body, link] = w.Actuated(i);
      w.hold_motors[i] = w.AddConstraint(std::make_unique<btMultiBodyJointMotor>(body, link, 0.0, kUnboundedImpulse));
    } else if (!hold && w.hold_motors[i]) {
      w.world.removeMultiBodyConstraint(w.hold_motors[i]);
      std::erase_if(w.constraints, [&](const auto& c) { return c.get() == w.hold_motors[i]; });
      w.hold_motors[i] = nullptr;
    }
  }
}

Eigen::Vector2d MultibodyModel::HoldLoad() const {
  Eigen::Vector2d tau = Eigen::Vector2d::Zero();
  if (!w_->stepped) return tau;
  for (int i = 0; i < 2; ++i) {
    if (auto* c = w_->hold_motors[i]) tau[i] = -c->getAppliedImpulse(0) / w_->dt;
  }
  return tau;
}

}  // namespace kinhaptics::engine::internal
