// `kinhaptics kinematics (serial|fivebar) --lengths ... (--dk T1,T2 | --ik X,Y)`: all solutions as JSON.
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <variant>

#include "cli_params.h"
#include "cli_verbs.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace kinhaptics::cli {
namespace {

namespace mech = kinhaptics::mechanisms;
using nlohmann::json;

struct KinematicsArgs {
  std::string lengths, dk, ik;
};

json SerialSolution(const mech::SerialArm& arm, const Eigen::Vector2d& q, bool singular = false) {
  const Eigen::Vector2d w(mech::WrapAngle(q.x()), mech::WrapAngle(q.y()));
  const Eigen::Vector2d p = mech::EndEffectorPosition(arm, w);
  return json{{"posture", mech::Posture(w)},
              {"theta", {w.x(), w.y()}},
              {"p", {p.x(), p.y()}},
              {"det_j", mech::JacobianDeterminant(arm, w)},
              {"index_j", mech::SingularityIndex(w)},
              {"singular", singular}};
}

json FiveBarSolution(const mech::FiveBar& fb, const mech::FiveBarConfig& c0, bool singular) {
  mech::FiveBarConfig c{mech::WrapAngle(c0.theta1), mech::WrapAngle(c0.theta2), mech::WrapAngle(c0.theta3),
                        mech::WrapAngle(c0.theta4)};
  const mech::WorkingMode wm = mech::GetWorkingMode(c);
  const Eigen::Vector2d p = mech::EndEffectorPosition(fb, c);
  return json{{"working_mode", {wm.s1, wm.s2}},
              {"assembly_mode", mech::AssemblyMode(c)},
              {"theta", {c.theta1, c.theta2}},
              {"theta3", c.theta3},
              {"theta4", c.theta4},
              {"p", {p.x(), p.y()}},
              {"det_a", mech::DeterminantA(fb, c)},
              {"det_b", mech::DeterminantB(fb, c)},
              {"index_a", mech::IndexA(c)},
              {"index_b", mech::IndexB(c)},
              {"singular", singular}};
}

// "singular" means the same in both directions: the configuration is a double root of the inverse problem
// (serial: both postures meet, det J = 0; five-bar: a type-1 singularity, det B = 0) or of the direct one
// (five-bar: both assembly modes meet, det A = 0), whichever direction was asked.
bool SameAngles(double a, double b) { return std::abs(mech::WrapAngle(a - b)) <= 1e-6; }

bool SerialSingular(const mech::SerialArm& arm, const Eigen::Vector2d& q) {
  const mech::SerialInverseSolutions ik = mech::DistinctInverseSolutions(arm, mech::EndEffectorPosition(arm, q));
  for (int i = 0; i < ik.count; ++i) {
    if (ik.singular[static_cast<std::size_t>(i)] && SameAngles(ik.q[static_cast<std::size_t>(i)].x(), q.x()) &&
        SameAngles(ik.q[static_cast<std::size_t>(i)].y(), q.y())) {
      return true;
    }
  }
  return false;
}

bool FiveBarSingular(const mech::FiveBar& fb, const mech::FiveBarConfig& c) {
  const auto flagged_match = [&](const mech::FiveBarSolutions& all) {
    for (int i = 0; i < all.count; ++i) {
      const mech::FiveBarConfig& o = all.c[static_cast<std::size_t>(i)];
      if (all.singular[static_cast<std::size_t>(i)] && SameAngles(o.theta1, c.theta1) &&
          SameAngles(o.theta2, c.theta2) && SameAngles(o.theta3, c.theta3) && SameAngles(o.theta4, c.theta4)) {
        return true;
      }
    }
    return false;
  };
  return flagged_match(mech::DistinctInverseSolutions(fb, mech::EndEffectorPosition(fb, c))) ||
         flagged_match(mech::DistinctDirectSolutions(fb, {c.theta1, c.theta2}));
}

int RunSerial(const KinematicsArgs& a) {
  const mech::SerialArm arm =
      std::get<mech::SerialArm>(ParamsWithLengths(mech::MechanismKind::kSerial, a.lengths).linkage);
  CheckLinkage(arm);
  json sols = json::array();
  if (!a.dk.empty()) {
    const auto t = ParseDoubleList(a.dk, 2, "--dk");
    const Eigen::Vector2d q(t[0], t[1]);
    sols.push_back(SerialSolution(arm, q, SerialSingular(arm, q)));
  } else {
    const auto p = ParseDoubleList(a.ik, 2, "--ik");
    // A double root (on a singular circle) is listed once, marked singular.
    const mech::SerialInverseSolutions all = mech::DistinctInverseSolutions(arm, {p[0], p[1]});
    for (int i = 0; i < all.count; ++i) sols.push_back(SerialSolution(arm, all.q[i], SerialSingular(arm, all.q[i])));
  }
  std::cout << json{{"mechanism", "serial"}, {"solutions", sols}}.dump() << "\n";
  return kExitOk;
}

int RunFiveBar(const KinematicsArgs& a) {
  const mech::FiveBar fb = std::get<mech::FiveBar>(ParamsWithLengths(mech::MechanismKind::kFiveBar, a.lengths).linkage);
  CheckLinkage(fb);
  json sols = json::array();
  if (!a.dk.empty()) {
    const auto t = ParseDoubleList(a.dk, 2, "--dk");
    const mech::FiveBarSolutions all = mech::DistinctDirectSolutions(fb, {t[0], t[1]});
    for (int i = 0; i < all.count; ++i) sols.push_back(FiveBarSolution(fb, all.c[i], FiveBarSingular(fb, all.c[i])));
  } else {
    const auto p = ParseDoubleList(a.ik, 2, "--ik");
    const mech::FiveBarSolutions all = mech::DistinctInverseSolutions(fb, {p[0], p[1]});
    for (int i = 0; i < all.count; ++i) sols.push_back(FiveBarSolution(fb, all.c[i], FiveBarSingular(fb, all.c[i])));
  }
  std::cout << json{{"mechanism", "fivebar"}, {"solutions", sols}}.dump() << "\n";
  return kExitOk;
}

// `kinematics serial|fivebar`'s flags after --lengths.
void AddFlags(CLI::App* cmd, mech::MechanismKind kind, const std::shared_ptr<KinematicsArgs>& args, VerbRun& run) {
  auto* dk = cmd->add_option("--dk", args->dk, "Direct kinematics at actuated angles T1,T2 [rad]");
  auto* ik = cmd->add_option("--ik", args->ik, "Inverse kinematics at the point X,Y [m]");
  dk->excludes(ik);
  cmd->callback([&run, args, kind] {
    if (args->dk.empty() == args->ik.empty()) {
      throw CLI::ValidationError("--dk/--ik", "give exactly one of --dk T1,T2 or --ik X,Y");
    }
    // Parse and validate here so that bad input is reported as a parse error (exit 2).
    static int (*const kRun[2])(const KinematicsArgs&) = {RunSerial, RunFiveBar};  // by mechanisms::Index
    run = [args, kind] { return kRun[mech::Index(kind)](*args); };
  });
}

}  // namespace

void AddKinematicsVerb(CLI::App& app, VerbRun& run) {
  AddMechanismVerb<KinematicsArgs>(
      app, "kinematics", "Direct or inverse kinematics of one mechanism, as JSON",
      {"Serial RR arm: theta1 absolute, theta2 relative", "Five-bar: A1 = (0, 0), A2 = (L0, 0), all angles absolute"},
      [&run](CLI::App* cmd, mech::MechanismKind kind, const auto& args) { AddFlags(cmd, kind, args, run); });
}

}  // namespace kinhaptics::cli
