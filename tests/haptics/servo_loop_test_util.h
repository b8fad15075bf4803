#pragma once
// Shared by the servo loop's tests (servo_loop_test.cpp: ticks and forces; servo_loop_stylus_test.cpp: the
// OpenHaptics stylus through the stand-in HD library; servo_loop_thread_test.cpp: the loop on its own thread
// and in real time): scenes, rigs and the stand-in force devices.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "fake_hd_client.h"
#include "kinhaptics/haptics/openhaptics_device.h"
#include "kinhaptics/haptics/scripted_hand.h"
#include "kinhaptics/haptics/servo_loop.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace kinhaptics::haptics::servo_test {

using engine::SimulationParams;

inline constexpr double kDt = 1e-3;
inline constexpr double kForceTol = 1e-9;  // forces are copied, not recomputed: only rounding

// Serial arm (l1 0.2, l2 0.15), kinematic, friction on the inside definer |sin theta2|.
inline SimulationParams SerialParams(double c, double f1, double f2) {
  SimulationParams p;
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(engine::MechanismKind::kSerial);
  p.behaviour = engine::Behaviour::kKinematic;
  p.rendering = mechanisms::RenderingMode::kInside;
  p.friction.c = c;
  p.friction.f1 = f1;
  p.friction.f2 = f2;
  return p;
}
// F(d) = c wherever |sin theta2| <= 0.99: a uniform friction over the region the tests use.
inline SimulationParams UniformFriction(double c) { return SerialParams(c, 1.0, 0.99); }

inline ScriptedHandParams StrongHand() {
  ScriptedHandParams h;
  h.max_peak_force = 10.0;  // no saturation in the friction tests: the device sees the raw rendering
  h.max_continuous_force = 8.0;
  return h;
}

inline ServoLoopConfig ConfigFor(const SimulationParams& p, DeviceKind start) {
  ServoLoopConfig c;
  c.sim = p;
  c.start_device = start;
  return c;
}

// A point of the serial arm at theta1 = t1, theta2 = t2, in W [m].
inline Eigen::Vector3d ArmPoint(const mechanisms::SerialArm& arm, double t1, double t2) {
  const Eigen::Vector2d p = mechanisms::EndEffectorPosition(arm, {t1, t2});
  return {p.x(), p.y(), 0.0};
}

struct Rig {
  MouseDevice mouse;
  ScriptedHand hand;
  std::unique_ptr<ServoLoop> loop;
  Rig(const SimulationParams& p, const ScriptedHandParams& hp, const std::vector<Eigen::Vector3d>& path) : hand(hp) {
    hand.SetPath(path);
    loop = std::make_unique<ServoLoop>(ConfigFor(p, DeviceKind::kScripted), ServoDevices{&mouse, &hand, nullptr});
    engine::Mode mode;
    EXPECT_TRUE(loop->simulation().Reset(path.front().head<2>(), mode));
  }
};

// A force device of these tests (1 N, in the scripted slot) that opens and never fails; Read is a subclass's.
class TestForceDevice : public Device {
 public:
  TestForceDevice() {
    info_.max_peak_force = info_.max_continuous_force = 1.0;
    info_.renders_force = true;
  }
  bool Open() override { return true; }
  void Close() override {}
  DeviceKind kind() const override { return DeviceKind::kScripted; }
  const DeviceInfo& info() const override { return info_; }
  bool WriteForce(const Eigen::Vector3d&) override { return true; }
  DeviceError error() const override { return DeviceError::kNone; }

 private:
  DeviceInfo info_;
};

struct StylusRig {
  FakeHdClient fake;
  MouseDevice mouse;
  OpenHapticsDevice stylus;
  std::unique_ptr<ServoLoop> loop;
  SimulationParams params;
  explicit StylusRig(const SimulationParams& p, bool open = true) : stylus(Params()), params(p) {
    fake.set_manual(1);
    if (open) {
      EXPECT_TRUE(stylus.Open());
    }
    ServoLoopConfig c = ConfigFor(p, DeviceKind::kStylus);
    c.stylus_mapping.offset_W = {0.0, 0.0};  // device origin at the scene origin, metres for metres
    loop = std::make_unique<ServoLoop>(c, ServoDevices{&mouse, nullptr, &stylus});
  }
  static OpenHapticsParams Params() {
    OpenHapticsParams p;
    p.library = FakeHdClient::Path();
    return p;
  }
  // One HD frame then one servo tick; the frame sends the force of the previous tick.
  void Step() {
    fake.run_frames(1);
    loop->Tick();
  }
  void PlaceStylus(const Eigen::Vector3d& p_m) { fake.set_hand(p_m.x() * 1e3, p_m.y() * 1e3, p_m.z() * 1e3, 0.0); }
};

// |f| of the forces the stand-in device got in frames [from, to).
inline std::vector<double> SentNorms(FakeHdClient& fake, long from, long to) {
  std::vector<double> n;
  for (long i = std::max(0L, from); i < to; ++i) {
    double f[3];
    fake.force(i, f);
    n.push_back(std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
  }
  return n;
}

// The largest fall of |f| from one frame to the next [N].
inline double LargestFall(const std::vector<double>& n) {
  double worst = 0;
  for (std::size_t i = 1; i < n.size(); ++i) worst = std::max(worst, n[i - 1] - n[i]);
  return worst;
}

// The sent force's fall limit: 0.1 N per 1 ms tick (ForceEnvelope::fall_rate), plus rounding [N].
inline const double kFallPerTick = ForceEnvelope{}.fall_rate * 1e-3 + 1e-12;

inline bool WaitFor(ServoLoop& loop, Snapshot* s, const std::function<bool(const Snapshot&)>& pred, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    loop.ReadSnapshot(s);
    if (pred(*s)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

}  // namespace kinhaptics::haptics::servo_test
