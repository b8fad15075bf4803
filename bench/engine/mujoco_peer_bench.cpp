// The engine's dynamic coupled step beside MuJoCo's mj_step on the same two linkages, from one interleaved
// run: both engines step in alternating blocks in this one process, so that a shared machine's load falls on
// both alike. Built only where Debian's libmujoco-dev is found (bench/engine/CMakeLists.txt); the program and
// its tests never link MuJoCo.
//
// The same models on both sides: the serial RR arm and the five-bar of mechanisms::DefaultLinkage, links of
// 0.05 kg as thin rods (centre of mass at mid-length, the engine's rod inertia about the link's own axes),
// horizontal plane (no gravity), dt 1 ms, explicit Euler, joint damping 0.002 N*m*s/rad as an explicit
// torque -c q_dot on every joint (the five-bar's joint at E as a torque pair on links 3 and 4), the coupler
// (K_c 2000 N/m, B_c 2 N*s/m) at the tip E, no contacts. The five-bar is closed by a point constraint at E
// (Bullet btMultiBodyPoint2Point, MuJoCo <connect>); "stops" puts a stop on both actuated joints at the
// start pose +- 0.05 rad (Bullet's JointStop rows, MuJoCo's hinge range); the proxy circles 2 cm around the
// start pose at 1 Hz, so that the arm runs into its stops (engine_bench's cases). MuJoCo keeps its default
// solver (Newton, 100 iterations at most, tolerance 1e-8), its constraints made as stiff as it allows
// (kStiffConstraints).
//
// Usage: engine_mujoco_peer [--rounds R] [--steps N]      the table (R rounds of N steps per engine and case)
//        engine_mujoco_peer --only bullet|mujoco --case C [--steps N]
//                                                         one engine, one case (0..3), no timing: for
//                                                         valgrind --tool=callgrind --toggle-collect='*PeerStep*'
#include <mujoco/mujoco.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "kinhaptics/engine/simulation.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace {

namespace ke = kinhaptics::engine;
namespace km = kinhaptics::mechanisms;

struct Case {
  const char* name;
  ke::MechanismKind kind;
  bool stops;
};
constexpr Case kCases[] = {{"serial", ke::MechanismKind::kSerial, false},
                           {"serial + joint limits", ke::MechanismKind::kSerial, true},
                           {"five-bar", ke::MechanismKind::kFiveBar, false},
                           {"five-bar + stops", ke::MechanismKind::kFiveBar, true}};

// The engine's parameters for a case (engine_bench's BenchParams, dynamic): the coupled step is all of it,
// the indices and the friction overlay on the proxy included (active over most of the path), which the
// MuJoCo side has no counterpart of.
ke::SimulationParams Params(const Case& c) {
  ke::SimulationParams p;
  p.linkage = km::DefaultLinkage(c.kind);
  p.behaviour = ke::Behaviour::kDynamic;
  p.friction.f1 = 0.9;
  if (c.stops) {
    const Eigen::Vector2d q = ke::Simulation(p).state().q;
    auto& limits = km::Limits(p.linkage);
    for (int i = 0; i < 2; ++i) limits[i] = {true, q[i] - 0.05, q[i] + 0.05};
  }
  return p;
}

// The proxy circles 2 cm around the start pose at 1 Hz (0.13 m/s).
ke::StepInput ProxyAt(const Eigen::Vector2d& c, int i) {
  const double t = i * 1e-3, w = 2.0 * M_PI, r = 0.02;
  return {c + r * Eigen::Vector2d(std::cos(w * t) - 1.0, std::sin(w * t)),
          r * w * Eigen::Vector2d(-std::sin(w * t), std::cos(w * t)), true};
}

// The engine's rod inertia (engine/src/multibody_model.cpp): about the link's axis a rod of 2 mm radius,
// across it m l^2 / 12.
std::string Inertial(double m, double l) {
  const double r = 2e-3, axial = 0.5 * m * r * r, transverse = m * l * l / 12.0;
  std::ostringstream os;
  os.precision(17);
  os << "<inertial pos='" << 0.5 * l << " 0 0' mass='" << m << "' diaginertia='" << axial << ' ' << transverse << ' '
     << transverse << "'/>";
  return os.str();
}

std::string Range(const km::JointLimit& l) {
  if (!l.enabled) return "";
  std::ostringstream os;
  os.precision(17);
  os << " limited='true' range='" << l.min << ' ' << l.max << "'";
  return os.str();
}

// A two-link chain at base (x, 0): joint a (absolute), joint b (relative), frames at the joints, x along the link.
std::string Chain(const char* name, double x, double m_a, double l_a, double m_b, double l_b,
                  const km::JointLimit& lim_a, const km::JointLimit& lim_b) {
  std::ostringstream os;
  os.precision(17);
  os << "<body name='" << name << "a' pos='" << x << " 0 0'>" << Inertial(m_a, l_a) << "<joint name='" << name
     << "ja' type='hinge' axis='0 0 1'" << Range(lim_a) << "/>"
     << "<body name='" << name << "b' pos='" << l_a << " 0 0'>" << Inertial(m_b, l_b) << "<joint name='" << name
     << "jb' type='hinge' axis='0 0 1'" << Range(lim_b) << "/></body></body>";
  return os.str();
}

// MuJoCo's constraints are soft; its defaults (solref 0.02 1, solimp 0.9 0.95) let this light, stiffly
// coupled five-bar's loop open by millimetres against its stops. As stiff as MuJoCo allows at dt 1 ms
// (a time constant of two steps, impedance 0.99): the loop closure and the stops held as in Bullet.
constexpr const char* kStiffConstraints =
    "<default><joint solreflimit='0.002 1' solimplimit='0.99 0.99 0.001'/>"
    "<equality solref='0.002 1' solimp='0.99 0.99 0.001'/></default>";

std::string ModelXml(const ke::SimulationParams& p) {
  const auto& m = p.physics.mass;
  std::ostringstream os;
  os.precision(17);
  os << "<mujoco><option timestep='" << p.dt << "' gravity='0 0 0' integrator='Euler'>"
     << "<flag contact='disable'/></option>" << kStiffConstraints << "<worldbody>";
  if (const km::SerialArm* arm = km::AsSerial(p.linkage)) {
    // theta2 is the relative joint: its stop is the second joint's range.
    os << Chain("s", 0.0, m[0], arm->l1, m[1], arm->l2, arm->limits[0], arm->limits[1]) << "</worldbody>";
  } else {
    const km::FiveBar& fb = *km::AsFiveBar(p.linkage);
    os << Chain("l", 0.0, m[0], fb.l1, m[2], fb.l3, fb.limits[0], {})
       << Chain("r", fb.l0, m[1], fb.l2, m[3], fb.l4, fb.limits[1], {});
    os << "</worldbody><equality><connect body1='lb' body2='rb' anchor='" << fb.l3 << " 0 0'/></equality>";
  }
  os << "</mujoco>";
  return os.str();
}

// MuJoCo's model of a case, at the engine's start pose, with the engine's coupler and damping.
class MujocoLinkage {
 public:
  explicit MujocoLinkage(const ke::SimulationParams& p, const ke::StepOutput& start) : p_(p) {
    const std::string xml = ModelXml(p);
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    if (mj_makeEmptyFileVFS(vfs.get(), "peer.xml", static_cast<int>(xml.size())) != 0)
      throw std::runtime_error("mjVFS");
    std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), "peer.xml")], xml.data(), xml.size());
    char error[1000] = "";
    m_ = mj_loadXML("peer.xml", vfs.get(), error, sizeof(error));
    mj_deleteVFS(vfs.get());
    if (m_ == nullptr) throw std::runtime_error(std::string("MuJoCo: ") + error + "\n" + xml);
    d_ = mj_makeData(m_);
    if (const km::FiveBar* fb = km::AsFiveBar(p.linkage)) {
      // The loop closes at E: the end of link 4 (frame at B2, x along the link), whatever qpos0 assembled.
      mjtNum* data = m_->eq_data;
      data[3] = fb->l4;
      data[4] = 0;
      data[5] = 0;
      const auto& q = start.q;
      d_->qpos[0] = q[0];
      d_->qpos[1] = start.theta3 - q[0];
      d_->qpos[2] = q[1];
      d_->qpos[3] = start.theta4 - q[1];
      tip_body_ = mj_name2id(m_, mjOBJ_BODY, "lb");
      tip_length_ = fb->l3;
    } else {
      d_->qpos[0] = start.q[0];
      d_->qpos[1] = start.q[1];
      tip_body_ = mj_name2id(m_, mjOBJ_BODY, "sb");
      tip_length_ = km::AsSerial(p.linkage)->l2;
    }
    mj_forward(m_, d_);
  }
  ~MujocoLinkage() {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }
  MujocoLinkage(const MujocoLinkage&) = delete;
  MujocoLinkage& operator=(const MujocoLinkage&) = delete;

  // The coupled step: E and its velocity from the joints (leg 1 for the five-bar), the coupler force on E at
  // the tip (a force at the tip link's centre of mass plus its moment), the damping torques, one mj_step.
  void Step(const ke::StepInput& in) {
    const mjtNum* q = d_->qpos;
    const mjtNum* qd = d_->qvel;
    const double l_a = km::IsSerial(p_.linkage) ? km::AsSerial(p_.linkage)->l1 : km::AsFiveBar(p_.linkage)->l1;
    const double a = q[0], b = q[0] + q[1], wa = qd[0], wb = qd[0] + qd[1];
    const Eigen::Vector2d ua(std::cos(a), std::sin(a)), ub(std::cos(b), std::sin(b)), na(-ua.y(), ua.x()),
        nb(-ub.y(), ub.x());
    const Eigen::Vector2d p_E = l_a * ua + tip_length_ * ub, v_E = l_a * wa * na + tip_length_ * wb * nb;
    const Eigen::Vector2d f = p_.coupler.stiffness * (in.p_WProxy - p_E) + p_.coupler.damping * (in.v_WProxy - v_E);
    const Eigen::Vector2d r = 0.5 * tip_length_ * ub;
    mjtNum* x = d_->xfrc_applied + 6 * tip_body_;
    x[0] = f.x();
    x[1] = f.y();
    x[5] = r.x() * f.y() - r.y() * f.x();
    const double c = p_.physics.joint_damping;
    for (int i = 0; i < m_->nv; ++i) d_->qfrc_applied[i] = -c * qd[i];
    if (m_->nv == 4) {
      // The joint at E: torque tau on link 3 (both joints of leg 1 carry it), -tau on link 4.
      const double tau = c * ((qd[2] + qd[3]) - (qd[0] + qd[1]));
      d_->qfrc_applied[0] += tau;
      d_->qfrc_applied[1] += tau;
      d_->qfrc_applied[2] -= tau;
      d_->qfrc_applied[3] -= tau;
    }
    mj_step(m_, d_);
  }

  Eigen::Vector2d TipPosition() const {
    const mjtNum* x = d_->xpos + 3 * tip_body_;
    const mjtNum* r = d_->xmat + 9 * tip_body_;
    return {x[0] + r[0] * tip_length_, x[1] + r[3] * tip_length_};
  }
  // Five-bar: |E of leg 1 - E of leg 2| at the last mj_step's kinematics [m].
  double LoopGap() const {
    if (m_->nv != 4) return 0;
    const int other = mj_name2id(m_, mjOBJ_BODY, "rb");
    const mjtNum* x = d_->xpos + 3 * other;
    const mjtNum* r = d_->xmat + 9 * other;
    const double l4 = km::AsFiveBar(p_.linkage)->l4;
    return (TipPosition() - Eigen::Vector2d(x[0] + r[0] * l4, x[1] + r[3] * l4)).norm();
  }

 private:
  ke::SimulationParams p_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  int tip_body_ = 0;
  double tip_length_ = 0;
};

// The two steps measured, out of line so that callgrind can collect exactly them (--toggle-collect).
__attribute__((noinline)) void BulletPeerStep(ke::Simulation& sim, const ke::StepInput& in) {
  const ke::StepOutput& out = sim.Step(in);
  asm volatile("" : : "r"(&out) : "memory");
}
__attribute__((noinline)) void MujocoPeerStep(MujocoLinkage& mj, const ke::StepInput& in) {
  mj.Step(in);
  asm volatile("" : : "r"(&mj) : "memory");
}

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Block {
  double wall_us = 0, cpu_us = 0;  // per step
};

struct Engines {
  ke::Simulation sim;
  MujocoLinkage mj;
  Eigen::Vector2d centre;
  int i_bullet = 0, i_mujoco = 0;
  explicit Engines(const ke::SimulationParams& p) : sim(p), mj(p, sim.state()), centre(sim.state().p_WE) {}

  template <typename F>
  static Block Time(int steps, F&& step) {
    const double c0 = ThreadCpuSeconds();
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < steps; ++k) step();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = ThreadCpuSeconds() - c0;
    return {1e6 * wall / steps, 1e6 * cpu / steps};
  }
  Block Bullet(int steps) {
    return Time(steps, [&] {
      BulletPeerStep(sim, ProxyAt(centre, ++i_bullet));
      if (i_bullet == 100000) i_bullet = 0;
    });
  }
  Block Mujoco(int steps) {
    return Time(steps, [&] {
      MujocoPeerStep(mj, ProxyAt(centre, ++i_mujoco));
      if (i_mujoco == 100000) i_mujoco = 0;
    });
  }
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int Usage() {
  std::fprintf(stderr,
               "usage: engine_mujoco_peer [--rounds R] [--steps N]\n"
               "       engine_mujoco_peer --only bullet|mujoco --case 0..3 [--steps N]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 15, steps = 20000, only_case = -1;
  std::string only;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (a + 1 >= argc) return Usage();
    const char* v = argv[++a];
    if (arg == "--rounds") {
      rounds = std::atoi(v);
    } else if (arg == "--steps") {
      steps = std::atoi(v);
    } else if (arg == "--only") {
      only = v;
    } else if (arg == "--case") {
      only_case = std::atoi(v);
    } else {
      return Usage();
    }
  }
  if (rounds < 1 || steps < 1) return Usage();
  if (!only.empty()) {
    if ((only != "bullet" && only != "mujoco") || only_case < 0 || only_case > 3) return Usage();
    Engines e(Params(kCases[only_case]));
    if (only == "bullet") {
      e.Bullet(steps);
    } else {
      e.Mujoco(steps);
    }
    std::printf("%s, %s: %d steps\n", only.c_str(), kCases[only_case].name, steps);
    return 0;
  }

  std::printf("engine_mujoco_peer: MuJoCo %s, %d rounds of %d steps per engine and case, alternating\n",
              mj_versionString(), rounds, steps);
  std::printf(
      "us per step (median over rounds; the ratio is Bullet's median / MuJoCo's, and the range of the\n"
      "rounds' own ratios)\n\n");
  std::printf(
      "| case | coupled Bullet step wall / cpu | MuJoCo mj_step wall / cpu | ratio wall | ratio cpu | rounds' wall "
      "ratios | loop gap B / M [m] |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
  for (const Case& c : kCases) {
    Engines e(Params(c));
    e.Bullet(2000);
    e.Mujoco(2000);
    std::vector<double> bw, bc, mw, mc, ratio;
    double gap_b = 0, gap_m = 0;
    for (int r = 0; r < rounds; ++r) {
      Block b, m;
      if (r % 2 == 0) {
        b = e.Bullet(steps);
        m = e.Mujoco(steps);
      } else {
        m = e.Mujoco(steps);
        b = e.Bullet(steps);
      }
      bw.push_back(b.wall_us);
      bc.push_back(b.cpu_us);
      mw.push_back(m.wall_us);
      mc.push_back(m.cpu_us);
      ratio.push_back(b.wall_us / m.wall_us);
      gap_b = std::max(gap_b, e.sim.state().loop_gap);
      gap_m = std::max(gap_m, e.mj.LoopGap());
    }
    std::printf("| %s | %.3f / %.3f | %.3f / %.3f | **%.2f** | %.2f | %.2f - %.2f | %.1e / %.1e |\n", c.name,
                Median(bw), Median(bc), Median(mw), Median(mc), Median(bw) / Median(mw), Median(bc) / Median(mc),
                *std::min_element(ratio.begin(), ratio.end()), *std::max_element(ratio.begin(), ratio.end()), gap_b,
                gap_m);
    std::fflush(stdout);
  }
  return 0;
}
