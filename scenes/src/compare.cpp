// Kinematic against dynamic: one case run in both behaviours, and the figures that tell them apart.
#include "kinhaptics/scenes/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

namespace kinhaptics::scenes {
namespace {

using engine::Behaviour;
using engine::MechanismKind;

// Arc-length step of the resampled paths for the Hausdorff distance [m]: well below the 1 mm a student
// could see on the map, and coarse enough to keep the n * m search short (a 0.5 m path: 1000 points).
constexpr double kResampleStep = 5e-4;
// At most this many resampled points per path (the search is n * m): a longer path gets a longer step.
constexpr double kMaxResampled = 20000;
// At most this many samples kept per run (a run of 1e6 s has 1e9 ticks): beyond, every other one is dropped
// and the recorder keeps every 2nd, 4th, ... tick. The figures themselves see every tick.
constexpr std::size_t kMaxSamples = 1 << 18;

using mechanisms::WrapAngle;

// Collects the figures tick by tick (the runner's on_tick_caught).
class Recorder {
 public:
  Recorder(const engine::SimulationParams& params, BehaviourFigures* fig, std::size_t expected_ticks)
      : params_(params), fig_(fig) {
    fig_->samples.reserve(std::min(expected_ticks, kMaxSamples));
  }

  void operator()(const haptics::Snapshot& s, bool caught) {
    const engine::StepOutput& o = s.step;
    const Eigen::Vector4d a(o.q.x(), o.q.y(), o.theta3, o.theta4);
    if (!caught) {
      prev_ = a;
      have_prev_ = true;
      prev_assembly_ = o.mode.assembly;
      prev_mode_ = o.mode;
      return;
    }
    if (fig_->samples.empty()) t0_ = o.time;
    const double dt = params_.dt;
    // A tick whose mode differs from the last one's is skipped for the rates: a commanded mode change puts
    // the linkage in its other branch at once (a jump of the joints, at rest, not a motion); a crossing in
    // dynamic behaviour is continuous and loses one tick of rates.
    if (have_prev_ && o.mode == prev_mode_) {
      Eigen::Vector4d w;
      for (int i = 0; i < 4; ++i) w[i] = WrapAngle(a[i] - prev_[i]) / dt;
      fig_->joint_speed_max_rad_s = std::max({fig_->joint_speed_max_rad_s, std::abs(w[0]), std::abs(w[1])});
      fig_->kinetic_energy_max_j = std::max(fig_->kinetic_energy_max_j,
                                            mechanisms::LinkKineticEnergy(params_.linkage, params_.physics.mass, a, w));
    }
    prev_ = a;
    have_prev_ = true;
    prev_mode_ = o.mode;
    if (o.mode.assembly != prev_assembly_) ++fig_->assembly_flips;  // the serial arm's never changes
    prev_assembly_ = o.mode.assembly;
    for (int i = 0; i < 2; ++i) {
      if (o.limit_torque[i] == 0.0) continue;  // not on a stop (or the coupler pulls it off)
      fig_->stop_impulse_nms += std::abs(o.limit_torque[i] + o.joint_torque[i]) * dt;
      fig_->stop_torque_max_nm = std::max(fig_->stop_torque_max_nm, std::abs(o.limit_torque[i]));
    }
    CompareSample c;
    c.time = o.time - t0_;
    c.p_WProxy = s.p_WProxy;
    c.p_WE = o.p_WE;
    c.lag = (s.p_WProxy - o.p_WE).norm();
    c.force = s.f_D_sent.norm();
    c.mode = o.mode;
    c.q = a;
    fig_->lag_max_m = std::max(fig_->lag_max_m, c.lag);
    if (ticks_++ % stride_ != 0) return;
    if (fig_->samples.size() >= kMaxSamples) {
      std::vector<CompareSample>& v = fig_->samples;
      for (std::size_t i = 0; 2 * i < v.size(); ++i) v[i] = v[2 * i];
      v.resize((v.size() + 1) / 2);
      stride_ *= 2;
    }
    fig_->samples.push_back(c);
  }

 private:
  const engine::SimulationParams& params_;
  BehaviourFigures* fig_;
  Eigen::Vector4d prev_ = Eigen::Vector4d::Zero();
  bool have_prev_ = false;
  int prev_assembly_ = 1;
  engine::Mode prev_mode_;
  double t0_ = 0;
  std::uint64_t ticks_ = 0, stride_ = 1;
};

// E's path (or the proxy's) resampled along its arc length.
std::vector<Eigen::Vector2d> Resample(const std::vector<CompareSample>& samples, bool proxy = false) {
  std::vector<Eigen::Vector2d> out;
  if (samples.empty()) return out;
  const auto at = [proxy](const CompareSample& s) -> const Eigen::Vector2d& { return proxy ? s.p_WProxy : s.p_WE; };
  double length = 0;
  for (std::size_t i = 1; i < samples.size(); ++i) length += (at(samples[i]) - at(samples[i - 1])).norm();
  const double step = std::max(kResampleStep, length / kMaxResampled);
  out.push_back(at(samples.front()));
  for (const CompareSample& s : samples) {
    // Every sample at least a step from the last kept one; a long step is split.
    const Eigen::Vector2d from = out.back();
    const double d = (at(s) - from).norm();
    if (d < step) continue;
    const int n = static_cast<int>(std::ceil(d / step));
    for (int k = 1; k <= n; ++k) out.push_back(from + (at(s) - from) * (static_cast<double>(k) / n));
  }
  return out;
}

// Largest distance from a point of a to its nearest point of b [m].
double DirectedHausdorff(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  double worst = 0;
  for (const Eigen::Vector2d& p : a) {
    double nearest = INFINITY;
    for (const Eigen::Vector2d& q : b) nearest = std::min(nearest, (p - q).squaredNorm());
    worst = std::max(worst, nearest);
  }
  return std::sqrt(worst);
}

nlohmann::ordered_json FiguresJson(const BehaviourFigures& f) {
  nlohmann::ordered_json j;
  j["reached"] = f.run.reached;
  j["stop_reason"] = f.run.stop_reason;
  j["time_s"] = f.run.time_s;
  j["path_length_m"] = f.run.path_length_m;
  j["lag_max_m"] = f.lag_max_m;
  j["off_path_max_m"] = f.off_path_max_m;
  j["joint_speed_max_rad_s"] = f.joint_speed_max_rad_s;
  j["kinetic_energy_max_j"] = f.kinetic_energy_max_j;
  j["singularity_crossings"] = f.run.singularity_crossings;
  j["assembly_flips"] = f.assembly_flips;
  j["mode_changes"] = f.run.mode_changes;
  j["stop_impulse_nms"] = f.stop_impulse_nms;
  j["stop_torque_max_nm"] = f.stop_torque_max_nm;
  j["force_max_n"] = f.run.force_max_n;
  j["index_min"] = f.run.index_min;
  return j;
}

}  // namespace

CompareResult CompareCase(const Scene& scene, RunOptions options) {
  CompareResult r;
  for (const Behaviour b : {Behaviour::kKinematic, Behaviour::kDynamic}) {
    BehaviourFigures& fig = b == Behaviour::kKinematic ? r.kinematic : r.dynamic;
    RunOptions o = options;
    o.behaviour = b;
    // The case's mechanism decides the params the recorder reads: look the case up the way RunCase does.
    const StudyCase* c = nullptr;
    if (o.case_name.empty()) {
      for (const auto& k : scene.cases) {
        if (!o.mechanism || k.mechanism == *o.mechanism) {
          c = &k;
          break;
        }
      }
    } else {
      c = o.mechanism ? scene.FindCase(o.case_name, *o.mechanism) : scene.FindCase(o.case_name);
    }
    if (c == nullptr) {
      RunCase(scene, o);  // throws the runner's message naming the flag
      continue;
    }
    engine::SimulationParams params = scene.Setup(c->mechanism).params;
    params.behaviour = b;
    const double timeout = o.timeout.value_or(c->timeout);
    const auto expected = static_cast<std::size_t>(std::min(timeout / params.dt, 2e6));
    Recorder rec(params, &fig, expected);
    o.on_tick_caught = [&rec](const haptics::Snapshot& s, bool caught) { rec(s, caught); };
    fig.run = RunCase(scene, o);
  }
  for (BehaviourFigures* f : {&r.kinematic, &r.dynamic}) {
    const auto e = Resample(f->samples), proxy = Resample(f->samples, true);
    if (!e.empty() && !proxy.empty()) f->off_path_max_m = DirectedHausdorff(e, proxy);
  }
  const auto pk = Resample(r.kinematic.samples), pd = Resample(r.dynamic.samples);
  if (!pk.empty() && !pd.empty()) {
    r.path_distance_max_m = std::max(DirectedHausdorff(pk, pd), DirectedHausdorff(pd, pk));
  }
  // Same time since the catch: each kinematic sample against the dynamic sample nearest in time after it
  // (the two runs keep samples at the same ticks until one of them thins its record).
  const auto& ks = r.kinematic.samples;
  const auto& ds = r.dynamic.samples;
  std::size_t j = 0;
  for (const CompareSample& k : ks) {
    while (j + 1 < ds.size() && ds[j].time < k.time - 1e-9) ++j;
    if (ds.empty() || ds[j].time < k.time - 1e-9) break;  // past the end of the shorter run
    r.same_time_distance_max_m = std::max(r.same_time_distance_max_m, (k.p_WE - ds[j].p_WE).norm());
  }
  return r;
}

void PrintCompare(std::ostream& out, const CompareResult& r) {
  const BehaviourFigures& k = r.kinematic;
  const BehaviourFigures& d = r.dynamic;
  out << k.run.mechanism << "/" << k.run.case_name << " (" << k.run.scene << "), the same scripted hand\n";
  std::ostringstream os;
  const auto row = [&os](const char* name, const std::string& a, const std::string& b) {
    os << std::left << std::setw(38) << name << std::right << std::setw(16) << a << std::setw(16) << b << "\n";
  };
  const auto num = [](double v, int precision) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(precision) << v;
    return s.str();
  };
  row("", "kinematic", "dynamic");
  row("reached", k.run.reached ? "yes" : "no (" + k.run.stop_reason + ")",
      d.run.reached ? "yes" : "no (" + d.run.stop_reason + ")");
  row("time [s]", num(k.run.time_s, 3), num(d.run.time_s, 3));
  row("path length [m]", num(k.run.path_length_m, 4), num(d.run.path_length_m, 4));
  row("largest proxy-to-E lag [mm]", num(k.lag_max_m * 1e3, 2), num(d.lag_max_m * 1e3, 2));
  row("largest E off the proxy's path [mm]", num(k.off_path_max_m * 1e3, 2), num(d.off_path_max_m * 1e3, 2));
  row("largest joint speed [rad/s]", num(k.joint_speed_max_rad_s, 2), num(d.joint_speed_max_rad_s, 2));
  row("kinetic energy peak [mJ]", num(k.kinetic_energy_max_j * 1e3, 3), num(d.kinetic_energy_max_j * 1e3, 3));
  row("singularity crossings", std::to_string(k.run.singularity_crossings),
      std::to_string(d.run.singularity_crossings));
  row("assembly mode flips", std::to_string(k.assembly_flips), std::to_string(d.assembly_flips));
  row("mode changes (commanded)", std::to_string(k.run.mode_changes), std::to_string(d.run.mode_changes));
  row("impulse at the stops [mN*m*s]", num(k.stop_impulse_nms * 1e3, 3), num(d.stop_impulse_nms * 1e3, 3));
  row("largest stop torque [N*m]", num(k.stop_torque_max_nm, 3), num(d.stop_torque_max_nm, 3));
  row("largest force sent [N]", num(k.run.force_max_n, 3), num(d.run.force_max_n, 3));
  out << os.str();
  out << "largest distance between the E paths: " << num(r.path_distance_max_m * 1e3, 2)
      << " mm (at the same time: " << num(r.same_time_distance_max_m * 1e3, 2) << " mm)\n";
}

std::string CompareJson(const CompareResult& r) {
  nlohmann::ordered_json j;
  j["scene"] = r.kinematic.run.scene;
  j["case"] = r.kinematic.run.case_name;
  j["mechanism"] = r.kinematic.run.mechanism;
  j["kinematic"] = FiguresJson(r.kinematic);
  j["dynamic"] = FiguresJson(r.dynamic);
  j["path_distance_max_m"] = r.path_distance_max_m;
  j["same_time_distance_max_m"] = r.same_time_distance_max_m;
  return j.dump();
}

}  // namespace kinhaptics::scenes
