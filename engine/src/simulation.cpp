#include "kinhaptics/engine/simulation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "kinematic_clamp.h"
#include "kinhaptics/engine/friction_proxy.h"
#include "multibody_model.h"
#include "obstacles.h"
#include "simulation_internal.h"

namespace kinhaptics::engine {
namespace {

using internal::EndEffector;
using mechanisms::FiveBarConfig;
using mechanisms::WrapAngle;

// Grid of actuated angles searched for a start pose or a pose after a rebuild, per axis.
constexpr int kGridSize = 120;
// A tracked mode sign changes only when its sine is clearly nonzero (a singular state keeps its mode).
constexpr double kModeHysteresis = 1e-9;
// Stability bound of the explicit coupler on the dynamic linkage (half the theoretical 4), see Validate.
constexpr double kMaxCouplerLoad = 2.0;
// Fastest kinematic E [m/s]: a larger finite difference is a jump (a re-catch), not a motion.
constexpr double kMaxKinematicSpeed = 10.0;
// Tolerance for "on a stop" in the kinematic behaviour [rad].
constexpr double kOnStopTol = 1e-9;
// Kinematic: the speed at which a clamped E may settle along a boundary beyond the proxy's own motion [m/s]
// (Impl::LimitSlide), and the re-clamps that shorten a move that went too far.
constexpr double kKinematicSettleSpeed = 0.05;
constexpr int kSlideLimitPasses = 3;

using mechanisms::ParamFault;
using mechanisms::ParamId;

ParamFault Field(ParamId id, int index, const char* expected, double got) {
  std::ostringstream os;
  os << "must be " << expected << ", got " << got;
  return {id, index, os.str()};
}

std::optional<ParamFault> ValidateObstacles(const ObstacleSet& o) {
  if (o.count < 0 || o.count > kMaxObstacles) {
    return Field(ParamId::kObstacle, -1, "in [0, 8] discs", static_cast<double>(o.count));
  }
  for (int i = 0; i < o.count; ++i) {
    const Disc& d = o.discs[i];
    if (!d.p_WC.allFinite()) {
      ParamFault f = Field(ParamId::kObstacle, i, "finite [m]", std::isfinite(d.p_WC.x()) ? d.p_WC.y() : d.p_WC.x());
      f.what = "center " + f.what;
      return f;
    }
    if (!std::isfinite(d.radius) || !(d.radius > 0.0)) {
      ParamFault f = Field(ParamId::kObstacle, i, "> 0 and finite [m]", d.radius);
      f.what = "radius " + f.what;
      return f;
    }
  }
  return std::nullopt;
}

FiveBarConfig ToConfig(const Eigen::Vector4d& q) { return {q[0], q[1], q[2], q[3]}; }

// The mode of a configuration, keeping each sign of `prev` while its sine is (almost) zero.
Mode TrackMode(const SimulationParams& p, const Eigen::Vector4d& q, const Mode& prev) {
  return mechanisms::TrackMode(Kind(p), q, prev, kModeHysteresis);
}

// A configuration's own mode; singular signs count as the asked mode's.
bool InMode(const SimulationParams& p, const Eigen::Vector4d& q, const Mode& mode) {
  return mechanisms::SameMode(Kind(p), TrackMode(p, q, mode), mode);
}

bool WithinStops(const SimulationParams& p, const Eigen::Vector4d& q) {
  const auto& limits = mechanisms::Limits(p.linkage);
  for (int i = 0; i < 2; ++i) {
    if (limits[i].enabled && !(q[i] >= limits[i].min && q[i] <= limits[i].max)) return false;
  }
  return true;
}

// The configuration for actuated angles (t1, t2) in the mode's assembly, with actuated angles moved into the
// stops' ranges; nullopt when it does not assemble, leaves the mode or lies beyond a stop.
std::optional<Eigen::Vector4d> FromActuated(const SimulationParams& p, const Mode& mode, double t1, double t2) {
  const auto& limits = mechanisms::Limits(p.linkage);
  t1 = mechanisms::UnwrapIntoRange(t1, limits[0]);
  t2 = mechanisms::UnwrapIntoRange(t2, limits[1]);
  const auto q = mechanisms::Assemble(p.linkage, {t1, t2}, mode.assembly, internal::kAssemblyMargin);
  if (!q || !InMode(p, *q, mode) || !WithinStops(p, *q)) return std::nullopt;
  return q;
}

double JointDistance(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  double d = 0;
  for (int i = 0; i < 4; ++i) d += std::abs(WrapAngle(a[i] - b[i]));
  return d;
}

// Grid over the actuated angles (the stops' ranges, or the full turn); calls f(t1, t2) for each node.
template <typename F>
void ForGrid(const SimulationParams& p, F&& f) {
  const auto& limits = mechanisms::Limits(p.linkage);
  auto range = [](const mechanisms::JointLimit& l) {
    return l.enabled ? std::pair{l.min, l.max} : std::pair{-mechanisms::kPi, mechanisms::kPi};
  };
  const auto [a0, b0] = range(limits[0]);
  const auto [a1, b1] = range(limits[1]);
  for (int i = 0; i <= kGridSize; ++i) {
    for (int j = 0; j <= kGridSize; ++j) {
      f(a0 + (b0 - a0) * i / kGridSize, a1 + (b1 - a1) * j / kGridSize);
    }
  }
}

mechanisms::Definers DefinersOf(const SimulationParams& p, const Eigen::Vector4d& q) {
  return mechanisms::ComputeDefiners(p.linkage, q);
}

// The documented start pose: in the mode, within the stops, the largest composed definer on the grid
// (farthest from singularities and stops).
std::optional<Eigen::Vector4d> StartPose(const SimulationParams& p, const Mode& mode) {
  std::optional<Eigen::Vector4d> best;
  double best_score = -1;
  const auto& limits = mechanisms::Limits(p.linkage);
  double mid[2];
  for (int i = 0; i < 2; ++i)
    mid[i] = limits[i].enabled ? 0.5 * (limits[i].min + limits[i].max) : 0.5 * mechanisms::kPi;
  ForGrid(p, [&](double t1, double t2) {
    const auto q = FromActuated(p, mode, t1, t2);
    if (!q) return;
    // Ties (a serial arm without stops) go to the actuated angles nearest the middle of their ranges
    // (pi / 2 without a stop: the arm or the legs point up).
    const double score =
        DefinersOf(p, *q).composed - 1e-9 * (std::abs(WrapAngle(t1 - mid[0])) + std::abs(WrapAngle(t2 - mid[1])));
    if (score > best_score) {
      best_score = score;
      best = q;
    }
  });
  return best;
}

// The configuration of the mode closest (joint space) to q_ref under params p: the same actuated angles
// moved onto the stops, or the same E, whichever is closer; the nearest grid node when neither exists.
std::optional<Eigen::Vector4d> NearestPose(const SimulationParams& p, const Mode& mode, const Eigen::Vector4d& q_ref,
                                           const Eigen::Vector2d& p_ref) {
  std::optional<Eigen::Vector4d> best;
  double best_d = std::numeric_limits<double>::infinity();
  auto consider = [&](const std::optional<Eigen::Vector4d>& q) {
    if (!q) return;
    const double d = JointDistance(*q, q_ref);
    if (d < best_d) {
      best_d = d;
      best = q;
    }
  };
  const auto& limits = mechanisms::Limits(p.linkage);
  double t1 = q_ref[0], t2 = q_ref[1];
  if (limits[0].enabled) t1 = std::clamp(mechanisms::UnwrapIntoRange(t1, limits[0]), limits[0].min, limits[0].max);
  if (limits[1].enabled) t2 = std::clamp(mechanisms::UnwrapIntoRange(t2, limits[1]), limits[1].min, limits[1].max);
  consider(FromActuated(p, mode, t1, t2));
  if (auto q = internal::SolveFeasible(p, mode, p_ref, q_ref)) consider(FromActuated(p, mode, (*q)[0], (*q)[1]));
  // The grid only when neither fits (a slider drag usually keeps the actuated angles valid: ~1 us, not ms).
  if (!best) ForGrid(p, [&](double a, double b) { consider(FromActuated(p, mode, a, b)); });
  return best;
}

}  // namespace

std::string_view ToString(Behaviour b) { return b == Behaviour::kKinematic ? "kinematic" : "dynamic"; }

std::optional<Behaviour> ParseBehaviour(std::string_view s) {
  if (s == "kinematic") return Behaviour::kKinematic;
  if (s == "dynamic") return Behaviour::kDynamic;
  return std::nullopt;
}

std::optional<ParamFault> Validate(const SimulationParams& p) {
  if (p.behaviour != Behaviour::kKinematic && p.behaviour != Behaviour::kDynamic) {
    return Field(ParamId::kBehaviour, -1, "kinematic or dynamic", static_cast<double>(p.behaviour));
  }
  if (p.rendering != mechanisms::RenderingMode::kInside && p.rendering != mechanisms::RenderingMode::kOutside &&
      p.rendering != mechanisms::RenderingMode::kComposed) {
    return Field(ParamId::kRendering, -1, "inside, outside or composed", static_cast<double>(p.rendering));
  }
  if (auto e = mechanisms::Validate(p.linkage)) return e;
  const int links = mechanisms::LinkCount(p.linkage);
  for (int i = 0; i < links; ++i) {
    const double m = p.physics.mass[i];
    if (!std::isfinite(m) || !(m > 0.0)) return Field(ParamId::kMass, i, "> 0 and finite [kg]", m);
  }
  if (!std::isfinite(p.physics.joint_damping) || p.physics.joint_damping < 0.0) {
    return Field(ParamId::kJointDamping, -1, ">= 0 and finite [N*m*s/rad]", p.physics.joint_damping);
  }
  if (!std::isfinite(p.physics.joint_friction) || p.physics.joint_friction < 0.0) {
    return Field(ParamId::kJointFriction, -1, ">= 0 and finite [N*m]", p.physics.joint_friction);
  }
  if (!std::isfinite(p.coupler.stiffness) || !(p.coupler.stiffness > 0.0)) {
    return Field(ParamId::kCouplerStiffness, -1, "> 0 and finite [N/m]", p.coupler.stiffness);
  }
  if (!std::isfinite(p.coupler.damping) || p.coupler.damping < 0.0) {
    return Field(ParamId::kCouplerDamping, -1, ">= 0 and finite [N*s/m]", p.coupler.damping);
  }
  if (auto e = mechanisms::Validate(p.friction)) return e;
  if (auto e = ValidateObstacles(p.obstacles)) return e;
  if (!std::isfinite(p.friction_stiffness) || !(p.friction_stiffness > 0.0)) {
    return Field(ParamId::kFrictionStiffness, -1, "> 0 and finite [N/m]", p.friction_stiffness);
  }
  // 10 us to 10 ms: the servo runs one step per tick, so a smaller step is a simulation that never gets
  // anywhere (and a time-out of millions of ticks).
  if (!std::isfinite(p.dt) || !(p.dt >= 1e-5) || p.dt > 0.01)
    return Field(ParamId::kDt, -1, "in [1e-5, 0.01] [s]", p.dt);
  if (p.behaviour == Behaviour::kDynamic) {
    // Joint damping is an explicit torque -c q_dot: stable for c dt / I < 2 with I the smallest inertia a
    // joint moves, at least the lightest link's about its own centre, m l^2 / 12.
    double i_min = std::numeric_limits<double>::infinity();
    const std::array<double, 4> lengths = mechanisms::LinkLengths(p.linkage);
    for (int i = 0; i < links; ++i) i_min = std::min(i_min, p.physics.mass[i] * lengths[i] * lengths[i] / 12.0);
    const double c_max = 2.0 * i_min / p.dt;
    if (p.physics.joint_damping > c_max) {
      std::ostringstream os;
      os << p.physics.joint_damping << " N*m*s/rad is unstable on these links at dt " << p.dt << " s: at most " << c_max
         << " (2 I / dt, I = m l^2 / 12 of the lightest link)";
      return ParamFault{ParamId::kJointDamping, -1, os.str()};
    }
  }
  if (p.behaviour == Behaviour::kDynamic) {
    // The coupler is integrated explicitly on the linkage: a spring-damper on a mass m is stable for
    // (K_c dt^2 + 2 B_c dt) / m < 4. m is the tip's effective mass, at least a quarter of the lightest link
    // (measured about 0.3 m for the RR arm); half the bound keeps a margin.
    double m_min = p.physics.mass[0];
    for (int i = 1; i < links; ++i) m_min = std::min(m_min, p.physics.mass[i]);
    const double m_eff = 0.25 * m_min;
    const double load = (p.coupler.stiffness * p.dt * p.dt + 2.0 * p.coupler.damping * p.dt) / m_eff;
    if (load > kMaxCouplerLoad) {
      std::ostringstream os;
      os << p.coupler.stiffness << " N/m with the coupler's damping " << p.coupler.damping
         << " N*s/m is unstable on links of " << m_min << " kg at dt " << p.dt
         << " s: need (K_c dt^2 + 2 B_c dt) / (m / 4) <= " << kMaxCouplerLoad << ", got " << load;
      return ParamFault{ParamId::kCouplerStiffness, -1, os.str()};
    }
  }
  return std::nullopt;
}

struct Simulation::Impl {
  SimulationParams params;
  std::unique_ptr<internal::MultibodyModel> model;  // dynamic behaviour only
  FrictionProxy friction;
  Eigen::Vector4d q = Eigen::Vector4d::Zero();      // continuous CONVENTIONS.md angles
  Eigen::Vector4d q_dot = Eigen::Vector4d::Zero();  // their rates
  Mode mode;                                        // the current (commanded or tracked) mode
  bool was_engaged = false;
  bool constraint_held = false;  // the last step held E at a boundary: the coupler is served first
  Eigen::Vector2d p_proxy_prev = Eigen::Vector2d::Zero();  // kinematic: the last step's proxy [m]
  double friction_scale = 1.0;  // the fitted c over the scene's c (StepInput::friction_scale)
  StepOutput out;

  explicit Impl(const SimulationParams& p)
      : params(p), friction(FrictionProxyParams{p.friction_stiffness, FrictionProxyParams{}.damping}) {}

  Eigen::Vector2d TipVelocity(const Eigen::Vector4d& qq, const Eigen::Vector4d& qd) const {
    return mechanisms::EndEffectorVelocity(params.linkage, qq, qd);
  }

  // Joint torques equivalent to a force f_E_W on E: J^T f (five-bar J = A^-1 B); zero on a parallel singularity.
  Eigen::Vector2d JointTorque(const Eigen::Vector4d& qq, const Eigen::Vector2d& f_E_W) const {
    const auto j = mechanisms::Jacobian(params.linkage, qq);
    return j ? Eigen::Vector2d(j->transpose() * f_E_W) : Eigen::Vector2d::Zero();
  }

  // Places the linkage at q, at rest (the friction anchor follows).
  void Place(const Eigen::Vector4d& qq) {
    q = qq;
    q_dot.setZero();
    mode = TrackMode(params, q, mode);
    if (model) model->SetState(q);
    friction.Reset(EndEffector(params, q));
    was_engaged = false;
    constraint_held = false;
    Fill(EndEffector(params, q), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), false);
    out.f_friction_W.setZero();
    out.f_intended_W.setZero();
    out.coupler_saturated = false;
    out.kinetic_energy = 0;
    out.coupler_work = 0;
    out.friction_magnitude = friction_scale * mechanisms::FrictionMagnitude(params.friction, out.definer);
  }

  // The coupler force f (on the proxy or on E) limited to l_c: unchanged within it; beyond it the spring
  // part K_c d (d the stretch) holds at the limited proxy (|K_c d| at most l_c), the damper part b is kept, and
  // the sum is scaled to l_c. Sets out.coupler_saturated.
  Eigen::Vector2d LimitCoupler(const Eigen::Vector2d& d, const Eigen::Vector2d& b, double l_c) {
    const double k = params.coupler.stiffness;
    Eigen::Vector2d f = k * d + b;
    out.coupler_saturated = false;
    if (f.norm() <= l_c) return f;
    out.coupler_saturated = true;
    const double spring = k * d.norm();
    f = (spring > l_c ? Eigen::Vector2d(d * (l_c / d.norm())) : Eigen::Vector2d(k * d)) + b;
    if (const double n = f.norm(); n > l_c) f *= l_c / n;
    return f;
  }

  void Build() {
    model.reset();
    if (params.behaviour == Behaviour::kDynamic) model = std::make_unique<internal::MultibodyModel>(params);
  }

  // Fills the output from the current state; f_coupler_W is the coupler force on the proxy.
  void Fill(const Eigen::Vector2d& p_WE, const Eigen::Vector2d& v_WE, const Eigen::Vector2d& f_coupler_W,
            bool clamped) {
    StepOutput& o = out;
    o.q = Eigen::Vector2d(WrapAngle(q[0]), WrapAngle(q[1]));
    o.theta3 = WrapAngle(q[2]);  // the serial arm's q[2], q[3] are 0
    o.theta4 = WrapAngle(q[3]);
    o.p_WE = p_WE;
    o.v_WE = v_WE;
    o.mode = mode;
    o.definers = DefinersOf(params, q);
    o.definer = o.definers.Get(params.rendering);
    o.limit_index = mechanisms::JointLimitIndex(params.linkage, q);
    o.loop_gap = 0;
    const mechanisms::SingularIndices indices = mechanisms::SingularityIndices(params.linkage, q);
    o.index_j = indices.j;
    o.index_a = indices.a;
    o.index_b = indices.b;
    o.obstacle_contact = internal::ContactDisc(params, q, p_WE);
    o.obstacle_penetration = internal::Penetration(params.obstacles, p_WE);
    o.f_coupler_W = f_coupler_W;
    o.joint_torque = JointTorque(q, -f_coupler_W);
    o.clamped = clamped;
    if (model) {
      o.limit_torque = model->LimitTorque();
      o.at_limit = model->AtLimit();
    } else {
      const Eigen::Vector2i on = internal::OnStop(params, q, kOnStopTol);
      o.at_limit = on.any();
      // A stop takes the coupler torque that pushes the joint into it (an upper stop pushes down only).
      for (int i = 0; i < 2; ++i) {
        const double into = -o.joint_torque[i];
        o.limit_torque[i] = on[i] > 0 ? std::min(0.0, into) : on[i] < 0 ? std::max(0.0, into) : 0.0;
      }
    }
  }

  // The friction overlay; force_limit: the envelope (the friction gets what the coupler left of it).
  // p_WX: the point the friction follows (see Step).
  void Friction(bool engaged, double force_limit, const Eigen::Vector2d& p_WX) {
    out.friction_magnitude = friction_scale * mechanisms::FrictionMagnitude(params.friction, out.definer);
    if (engaged) {
      out.f_friction_W = friction.Update(p_WX, out.friction_magnitude, params.dt);
      out.friction_sliding = out.friction_magnitude > 0.0 && !friction.stuck();
    } else {
      out.friction_sliding = false;
      friction.Reset(p_WX);
      out.f_friction_W.setZero();
    }
    out.f_intended_W += out.f_friction_W;
    const double room = std::max(0.0, force_limit - out.f_coupler_W.norm());
    out.friction_squeezed = false;
    if (const double n = out.f_friction_W.norm(); n > room) {
      out.f_friction_W *= room / n;
      out.friction_squeezed = true;
    }
  }

  // A clamped E slides along the boundary no farther in a step than the proxy moved in it (plus a settling
  // allowance, kKinematicSettleSpeed dt, so that E comes to rest at the boundary point nearest a proxy that
  // stopped): the projection of a proxy far past a stop onto the stop's circle moves faster than the proxy
  // when the proxy passes near the circle's centre (E whipped round at twice the hand's speed), and the
  // coupler's damper then acted on a motion the clamp made. The move is shortened toward the clamp's point
  // and clamped again; E stays held (the proxy is not at E).
  // Returns false when the move is still longer than the allowance.
  bool LimitSlide(internal::ClampResult* r, const Eigen::Vector2d& p_prev, double proxy_move) const {
    const double allowed = proxy_move + kKinematicSettleSpeed * params.dt;
    Eigen::Vector2d step = r->p_WE - p_prev;
    for (int k = 0; k < kSlideLimitPasses; ++k) {
      const double moved = (r->p_WE - p_prev).norm();
      if (!(moved > allowed)) return true;
      step *= allowed / moved;
      internal::ClampResult shorter = internal::ClampToward(params, mode, q, p_prev, p_prev + step);
      if ((shorter.p_WE - p_prev).norm() >= moved) break;
      shorter.clamped = true;
      *r = shorter;
    }
    // Whatever is left over after the passes (the shortened move's clamp landed farther than aimed): a last
    // move along the chord, kept only when it is feasible.
    const double moved = (r->p_WE - p_prev).norm();
    if (moved > allowed) {
      const Eigen::Vector2d aim = p_prev + (r->p_WE - p_prev) * (allowed / moved);
      if (const auto qq = internal::SolveFeasible(params, mode, aim, q)) {
        r->q = *qq;
        r->p_WE = aim;
      }
    }
    return !((r->p_WE - p_prev).norm() > allowed * (1.0 + 1e-9));
  }

  void StepKinematic(const StepInput& in, bool engaged, double l_c) {
    const Eigen::Vector2d p_prev = out.p_WE;
    out.coupler_saturated = false;
    if (!engaged) {
      q_dot.setZero();
      p_proxy_prev = in.p_WProxy;
      Fill(p_prev, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), false);
      out.f_intended_W.setZero();
      return;
    }
    internal::ClampResult r = internal::ClampToward(params, mode, q, p_prev, in.p_WProxy);
    // A clamped move that stays longer than the slide allowance (the clamp jumped E, e.g. onto a corner of
    // two boundaries): the coupler's damper sees E at rest, not the jump.
    bool jumped = false;
    if (was_engaged && r.clamped) jumped = !LimitSlide(&r, p_prev, (in.p_WProxy - p_proxy_prev).norm());
    p_proxy_prev = in.p_WProxy;
    const Eigen::Vector4d q_prev = q;
    q = r.q;
    const double inv_dt = 1.0 / params.dt;
    // E's velocity by finite difference, except where the difference is not a motion: on the catch step
    // (E may jump onto the proxy) and after a jump faster than kMaxKinematicSpeed (E re-caught the proxy
    // elsewhere); then E moves with the proxy it follows, or rests on the boundary.
    const Eigen::Vector2d v_rest = r.clamped ? Eigen::Vector2d::Zero() : in.v_WProxy;
    Eigen::Vector2d v = (r.p_WE - p_prev) * inv_dt;
    if (!was_engaged || jumped || !(v.norm() <= kMaxKinematicSpeed)) v = v_rest;
    q_dot = was_engaged ? Eigen::Vector4d((q - q_prev) * inv_dt) : Eigen::Vector4d::Zero();
    // E is massless and rigidly follows a proxy it reaches: no force then. Clamped, the spring stretches.
    Eigen::Vector2d f = Eigen::Vector2d::Zero();
    out.f_intended_W.setZero();
    if (r.clamped) {
      const Eigen::Vector2d d = r.p_WE - in.p_WProxy;
      const Eigen::Vector2d b = params.coupler.damping * (v - in.v_WProxy);
      out.f_intended_W = params.coupler.stiffness * d + b;
      f = LimitCoupler(d, b, l_c);
    }
    Fill(r.p_WE, v, f, r.clamped);
  }

  void StepDynamic(const StepInput& in, bool engaged, double l_c) {
    const Eigen::Vector4d q_before = q;
    const Eigen::Vector2d p_E = EndEffector(params, q);
    const Eigen::Vector2d v_E = TipVelocity(q, q_dot);
    Eigen::Vector2d f_E = Eigen::Vector2d::Zero();
    Eigen::Vector2d f_E_intended = Eigen::Vector2d::Zero();
    out.coupler_saturated = false;
    if (engaged) {
      const Eigen::Vector2d d = in.p_WProxy - p_E;
      const Eigen::Vector2d b = params.coupler.damping * (in.v_WProxy - v_E);
      f_E_intended = params.coupler.stiffness * d + b;
      f_E = LimitCoupler(d, b, l_c);
    }
    const double work_before = out.coupler_work;
    model->Step(f_E);
    const internal::MultibodyState s = model->State();
    if (!s.q.allFinite() || !s.q_dot.allFinite()) {
      // A blown-up step (should not happen with valid params): back to the last good state, at rest.
      model->SetState(q_before);
      q_dot.setZero();
      f_E.setZero();
    } else {
      q = s.q;
      q_dot = s.q_dot;
    }
    // The energy bound: no step leaves more kinetic energy than there was plus the work the applied force
    // did on E in it (the stops' Baumgarte correction and the explicit coupler can add a little); the
    // excess is taken out of the joint rates, all in proportion.
    const Eigen::Vector2d p_E_after = EndEffector(params, q);
    const double work_step = f_E.dot(p_E_after - p_E);
    const double ke_allowed = std::max(0.0, out.kinetic_energy + work_step);
    double ke = model->KineticEnergy();
    if (ke > ke_allowed) {
      model->ScaleVelocities(ke > 0.0 ? std::sqrt(ke_allowed / ke) : 0.0);
      q_dot = model->State().q_dot;
      ke = model->KineticEnergy();
    }
    mode = TrackMode(params, q, mode);
    const bool saturated = out.coupler_saturated;
    Fill(p_E_after, TipVelocity(q, q_dot), -f_E, false);
    out.coupler_saturated = saturated;
    out.f_intended_W = -f_E_intended;
    out.kinetic_energy = ke;
    out.coupler_work = work_before + work_step;
    // The joint torques of the force that was applied, at the configuration it was applied in.
    out.joint_torque = JointTorque(q_before, f_E);
    out.loop_gap = mechanisms::LoopGap(params.linkage, q, out.p_WE);
  }
};

Simulation::Simulation(const SimulationParams& params, const Mode& start_mode) {
  if (auto e = Validate(params)) throw std::invalid_argument(mechanisms::ToString(*e));
  impl_ = std::make_unique<Impl>(params);
  impl_->mode = start_mode;
  const auto q = StartPose(params, start_mode);
  if (!q) {
    throw std::invalid_argument("start mode has no configuration within the joint limits for these params");
  }
  impl_->Build();
  impl_->Place(*q);
}

Simulation::Simulation(const SimulationParams& params, const Mode& start_mode, const Eigen::Vector2d& p_WStart) {
  if (auto e = Validate(params)) throw std::invalid_argument(mechanisms::ToString(*e));
  impl_ = std::make_unique<Impl>(params);
  impl_->mode = start_mode;
  impl_->Build();
  if (Reset(p_WStart, start_mode)) return;
  const auto q = StartPose(params, start_mode);
  if (!q) {
    throw std::invalid_argument("start mode has no configuration within the joint limits for these params");
  }
  impl_->Place(*q);
}

Simulation::~Simulation() = default;

const StepOutput& Simulation::Step(const StepInput& in) {
  Impl& s = *impl_;
  const bool engaged = in.engaged && in.p_WProxy.allFinite() && in.v_WProxy.allFinite();
  // The envelope: a non-finite or negative limit sends nothing; the friction keeps its last share.
  const double limit = in.force_limit >= 0.0 ? in.force_limit : 0.0;  // NaN -> 0, +inf stays
  s.friction_scale = std::isfinite(in.friction_scale) ? std::clamp(in.friction_scale, 0.0, 1.0) : 0.0;
  // The constraint first: while E is held at a boundary (the last step's kinematic clamp, a dynamic joint
  // on its stop, E on an obstacle's rim) the coupler's reaction is what keeps the hand out, and it gets the
  // whole limit; the friction gets what it leaves. Elsewhere the friction keeps the share it had.
  const bool constraint_first = s.constraint_held;
  const double l_c = constraint_first ? limit : std::max(0.0, limit - s.out.f_friction_W.norm());
  if (s.model) {
    s.StepDynamic(in, engaged, l_c);
  } else {
    s.StepKinematic(in, engaged, l_c);
  }
  // The friction acts on the hand; in the dynamic behaviour it follows the proxy (the hand's own point),
  // not E: following E, which lags the proxy through the lightly damped coupler, made the hold spring
  // non-collocated and a slow hand chattered at ~30 Hz (E and the hand move together once the coupler has
  // settled, so the friction still opposes E's steady motion). Kinematic: E, which follows the proxy.
  const bool follow_proxy = s.model != nullptr && in.p_WProxy.allFinite();
  s.Friction(engaged, limit, follow_proxy ? Eigen::Vector2d(in.p_WProxy) : Eigen::Vector2d(s.out.p_WE));
  s.out.constraint_first = constraint_first;
  s.constraint_held = engaged && (s.out.clamped || s.out.obstacle_contact >= 0 || (s.model && s.out.at_limit));
  s.was_engaged = engaged;
  s.out.time += s.params.dt;
  return s.out;
}

const StepOutput& Simulation::state() const { return impl_->out; }
const SimulationParams& Simulation::params() const { return impl_->params; }

bool Simulation::Reset(const Eigen::Vector2d& p_WE, const Mode& mode) {
  Impl& s = *impl_;
  if (!p_WE.allFinite()) return false;
  // The joint-jump guard does not apply to a reset: solve near the current pose, then accept any branch.
  auto raw = [&]() -> std::optional<Eigen::Vector4d> {
    const auto c = mechanisms::SolveInverse(s.params.linkage, p_WE, mode);
    if (!c) return std::nullopt;
    if (mechanisms::IsSerial(s.params.linkage)) return FromActuated(s.params, mode, (*c)[0], (*c)[1]);
    Mode m = mode;
    m.assembly = mechanisms::AssemblyMode(ToConfig(*c));
    if (m.assembly != mode.assembly) return std::nullopt;
    auto q = FromActuated(s.params, m, (*c)[0], (*c)[1]);
    if (q && (internal::EndEffector(s.params, *q) - p_WE).norm() > 1e-9) return std::nullopt;
    return q;
  }();
  if (!raw) return false;
  s.mode = mode;
  s.Place(*raw);
  return true;
}

bool Simulation::ResetJoints(const Eigen::Vector2d& q, int assembly_mode) {
  Impl& s = *impl_;
  if (!q.allFinite()) return false;
  Mode m = s.mode;
  m.assembly = assembly_mode >= 0 ? 1 : -1;
  const auto assembled = mechanisms::Assemble(s.params.linkage, q, m.assembly, internal::kAssemblyMargin);
  if (!assembled) return false;
  Eigen::Vector4d full = *assembled;
  const auto& limits = mechanisms::Limits(s.params.linkage);
  Eigen::Vector2d shift;  // of the actuated angles into their stops' ranges
  for (int i = 0; i < 2; ++i) {
    if (!mechanisms::WithinLimit(full[i], limits[i])) return false;
    const double u = mechanisms::UnwrapIntoRange(full[i], limits[i]);
    shift[i] = u - full[i];
    full[i] = u;
  }
  if (!mechanisms::IsSerial(s.params.linkage)) {
    // The passive angles near their leg's actuated one, shifted with it (t3 - t1, t4 - t2 kept).
    full[2] = q[0] + WrapAngle(full[2] - q[0]) + shift[0];
    full[3] = q[1] + WrapAngle(full[3] - q[1]) + shift[1];
  }
  // The configuration's own mode (a singular sign keeps the current one).
  s.mode = TrackMode(s.params, full, m);
  s.Place(full);
  return true;
}

bool Simulation::SetMode(const Mode& mode) {
  Impl& s = *impl_;
  const Eigen::Vector2d p_WE = internal::EndEffector(s.params, s.q);
  const auto c = mechanisms::SolveInverse(s.params.linkage, p_WE, mode);
  if (!c) return false;
  Mode m;
  if (mechanisms::IsSerial(s.params.linkage)) {
    m = s.mode;
    m.posture = mode.posture;
  } else {
    // Five-bar: the assembly mode follows from the working mode at E.
    m.working = mode.working;
    m.assembly = mechanisms::AssemblyMode(ToConfig(*c));
  }
  const auto full = FromActuated(s.params, m, (*c)[0], (*c)[1]);
  if (!full) return false;
  s.mode = m;
  s.Place(*full);
  return true;
}

std::optional<std::string> Simulation::SetParams(const SimulationParams& params) {
  if (auto e = Validate(params)) return mechanisms::ToString(*e);
  Impl& s = *impl_;
  const Eigen::Vector2d p_WE = internal::EndEffector(s.params, s.q);
  Mode mode = s.mode;
  const bool same_kind = Kind(params) == Kind(s.params);
  if (!same_kind) mode = Mode{};
  const auto q = same_kind ? NearestPose(params, mode, s.q, p_WE) : StartPose(params, mode);
  if (!q) return std::string("no configuration of the current mode fits the new parameters");
  const double time = s.out.time;
  s.params = params;
  s.friction = FrictionProxy(FrictionProxyParams{params.friction_stiffness, FrictionProxyParams{}.damping});
  s.mode = mode;
  s.Build();
  s.Place(*q);
  s.out.time = time;
  return std::nullopt;
}

namespace internal {
MultibodyModel* SimulationAccess::Model(Simulation& sim) { return sim.impl_->model.get(); }
MultibodyModel* GetMultibodyModel(Simulation& sim) { return SimulationAccess::Model(sim); }
}  // namespace internal

}  // namespace kinhaptics::engine
