// The stand-in board as strict as the V0.3 firmware (tests/haptics/fake_haply), and the driver against what
// that strictness exposes: the per-motor torque clamp, encoder counts that a set-up rewrites, whole-count
// angles, USB latency, id 0, and zero torque when the process is told to end.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <Eigen/LU>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <numbers>
#include <thread>
#include <vector>

#include "fake_haply.h"
#include "haply_rig.h"
#include "kinhaptics/haptics/exit_guard.h"
#include "kinhaptics/haptics/haply_device.h"
#include "kinhaptics/haptics/mapping.h"
#include "kinhaptics/haptics/mouse_device.h"
#include "kinhaptics/haptics/servo_loop.h"

namespace kinhaptics::haptics {
namespace {

using testing::FakeHaplyBoard;
using testing::FakeHaplyConfig;
using testing::ParamsFor;
using testing::StylusLoopConfig;

bool WaitFor(const std::function<bool()>& ok, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (ok()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return ok();
}

// The host's side of the port, byte by byte (no driver).
class RawHost {
 public:
  explicit RawHost(const std::string& port) {
    fd_ = ::open(port.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    termios t{};
    tcgetattr(fd_, &t);
    cfmakeraw(&t);
    tcsetattr(fd_, TCSANOW, &t);
  }
  ~RawHost() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  void Write(const std::vector<std::uint8_t>& b) {
    ASSERT_EQ(::write(fd_, b.data(), b.size()), static_cast<ssize_t>(b.size()));
  }
  // What arrives until `quiet` s pass without a byte (or `total` s).
  std::vector<std::uint8_t> Read(double quiet = 0.05, double total = 3.0) {
    std::vector<std::uint8_t> out;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(total);
    auto last = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() < end) {
      std::uint8_t b[64];
      const ssize_t r = ::read(fd_, b, sizeof b);
      if (r > 0) {
        out.insert(out.end(), b, b + r);
        last = std::chrono::steady_clock::now();
      } else if (!out.empty() && std::chrono::steady_clock::now() - last > std::chrono::duration<double>(quiet)) {
        break;
      } else {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
    }
    return out;
  }

 private:
  int fd_ = -1;
};

std::vector<std::uint8_t> Torques(std::uint8_t id, float t_port1, float t_port2) {
  std::vector<std::uint8_t> b(10);
  b[0] = 2;
  b[1] = id;
  PutHaplyFloat(t_port1, b.data() + 2);
  PutHaplyFloat(t_port2, b.data() + 6);
  return b;
}

std::vector<std::uint8_t> SetupPacket(const HaplyParams& p) {
  std::vector<std::uint8_t> b(64);
  b.resize(EncodeHaplySetup(p, b.data(), b.size()));
  return b;
}

// --- The stand-in as strict as the firmware ---------------------------------------------------------------

TEST(HaplyStrictBoardTest, BeforeASetUpTorquesGetOneByteAndTheirZeroFloatsAreResets) {
  FakeHaplyConfig cfg;
  cfg.set_up_at_start = false;
  FakeHaplyBoard board(cfg);
  ASSERT_TRUE(board.Start());
  RawHost host(board.port());
  ASSERT_TRUE(host.ok());
  host.Write(Torques(5, 0.0f, 0.0f));
  const auto a = host.Read();
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0], 5);
  ASSERT_TRUE(WaitFor([&] { return board.Observe().resets == 4; }, 1.0)) << board.Observe().resets;
  EXPECT_EQ(board.Observe().short_answers, 1u);
}

TEST(HaplyStrictBoardTest, AnotherIdGetsOneByteAndItsZeroFloatsUndoTheSetUp) {
  FakeHaplyBoard board(FakeHaplyConfig{});  // set up for id 5
  ASSERT_TRUE(board.Start());
  RawHost host(board.port());
  host.Write(Torques(5, 0.0f, 0.0f));
  EXPECT_EQ(host.Read().size(), 9u);
  host.Write(Torques(7, 0.0f, 0.0f));
  const auto a = host.Read();
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0], 7);
  ASSERT_TRUE(WaitFor([&] { return board.Observe().owner[0] == 0; }, 1.0));
  host.Write(Torques(5, 0.0f, 0.0f));
  EXPECT_EQ(host.Read().size(), 1u) << "the set-up should have been undone";
}

TEST(HaplyStrictBoardTest, APacketSplitAfterItsTypeByteAnswersFfAndLosesSync) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start());
  RawHost host(board.port());
  auto pkt = Torques(5, 0.01f, 0.01f);
  host.Write({pkt[0]});
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  host.Write(std::vector<std::uint8_t>(pkt.begin() + 1, pkt.end()));
  const auto a = host.Read();
  ASSERT_GE(a.size(), 1u);
  EXPECT_EQ(a[0], 0xff);
  EXPECT_EQ(board.Observe().tau_applied, Eigen::Vector2d::Zero()) << "the torques were applied after all";
}

TEST(HaplyStrictBoardTest, Id0IsAnsweredWith29Bytes) {
  FakeHaplyConfig cfg;
  cfg.set_up_at_start = false;
  FakeHaplyBoard board(cfg);
  ASSERT_TRUE(board.Start());
  RawHost host(board.port());
  host.Write(Torques(0, 0.0f, 0.0f));
  EXPECT_EQ(host.Read(0.2, 4.0).size(), 29u);  // after the firmware's 1 s wait for floats that never come
}

TEST(HaplyStrictBoardTest, DirectionBytesAreAppliedAndEachMotorIsClampedOnItsOwn) {
  FakeHaplyConfig cfg;
  cfg.set_up_at_start = false;
  FakeHaplyBoard board(cfg);
  ASSERT_TRUE(board.Start());
  RawHost host(board.port());
  HaplyParams p;
  p.motor_direction[0] = kHaplyCw;  // theta1's motor (port 2) the other way
  host.Write(SetupPacket(p));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  host.Write(Torques(5, 0.05f, 0.2f));  // port 1: theta2, port 2: theta1
  EXPECT_EQ(host.Read().size(), 9u);
  const auto o = board.Observe();
  EXPECT_NEAR(o.tau_applied[1], 0.05, 0.123 / 1023 + 1e-12);
  EXPECT_NEAR(o.tau_applied[0], -0.123, 1e-12) << "clamped to MAX_TORQUE, turned by its direction byte";
  EXPECT_EQ(o.clamped, 1u);
}

TEST(HaplyStrictBoardTest, EncoderCountsSurviveAResetAndASetUpRewritesThemWhereverTheHandleIs) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start());
  const Eigen::Vector2d away = board.RestPosition() + Eigen::Vector2d(0.0, 0.065);
  board.Freeze(away);
  RawHost host(board.port());
  HaplyParams p;
  auto angles = [&] {
    host.Write(Torques(5, 0.0f, 0.0f));
    const auto a = host.Read();
    Eigen::Vector2d q(NAN, NAN);
    EXPECT_TRUE(DecodeHaplyAngles(p, a.data(), a.size(), &q)) << a.size() << " bytes";
    return q;
  };
  const Eigen::Vector2d before = angles();
  EXPECT_LT((before - board.Observe().q).cwiseAbs().maxCoeff(), 2.5 * 2 * std::numbers::pi / 2440);
  host.Write({0, 5});          // a reset: the counts stay
  host.Write(SetupPacket(p));  // the set-up: offsets written here, 65 mm from rest
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const Eigen::Vector2d after = angles();
  EXPECT_NEAR(after[0] * 180 / std::numbers::pi, 168.0, 0.15);
  EXPECT_NEAR(after[1] * 180 / std::numbers::pi, 12.0, 0.15);
}

TEST(HaplyStrictBoardTest, WholeCountsByDefaultAndAnswersLateWithLatency) {
  FakeHaplyConfig cfg;
  cfg.latency = 0.006;
  FakeHaplyBoard board(cfg);
  ASSERT_TRUE(board.Start());
  board.Freeze({0.03, 0.1});
  RawHost host(board.port());
  const auto t0 = std::chrono::steady_clock::now();
  host.Write(Torques(5, 0.0f, 0.0f));
  const auto a = host.Read(0.02);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(a.size(), 9u);
  EXPECT_GE(took, 0.006);
  for (int k = 0; k < 2; ++k) {
    const double counts = GetHaplyFloat(a.data() + 1 + 4 * k) * 2440.0 / 360.0;
    EXPECT_NEAR(counts, std::round(counts), 1e-3) << "not a whole count";
  }
}

// --- The driver against it ----------------------------------------------------------------------------------

// The handle position the driver reports against the board's truth, once fresh answers have come.
double PositionError(HaplyDevice& dev, const FakeHaplyBoard& board) {
  const std::uint64_t f0 = dev.good_frames();
  EXPECT_TRUE(WaitFor([&] { return dev.good_frames() >= f0 + 5; }, 4.0));
  DeviceState s;
  EXPECT_TRUE(dev.Read(&s));
  return (s.p_D.head<2>() - PantographToDevice(board.Observe().p_PE)).norm();
}

TEST(HaplyDriverStrictTest, AReopenWithTheHandle65mmFromRestKeepsItsPosition) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start());
  const Eigen::Vector2d away = board.RestPosition() + Eigen::Vector2d(0.0, 0.065);
  board.Freeze(away);
  HaplyDevice dev(ParamsFor(board));
  ASSERT_TRUE(dev.Open()) << dev.message();
  EXPECT_LT(PositionError(dev, board), 5e-4) << dev.message();
  dev.Close();
  ASSERT_TRUE(dev.Open()) << dev.message();  // the Device panel's reconnect
  EXPECT_LT(PositionError(dev, board), 5e-4);
  EXPECT_EQ(board.Observe().setups, 0u);
  dev.Close();
  HaplyDevice again(ParamsFor(board));  // a new session
  ASSERT_TRUE(again.Open()) << again.message();
  EXPECT_LT(PositionError(again, board), 5e-4);
}

TEST(HaplyDriverStrictTest, ABoardNotSetUpAsksForTheHandleParkedThenSetsItUp) {
  FakeHaplyConfig cfg;
  cfg.set_up_at_start = false;
  FakeHaplyBoard board(cfg);
  ASSERT_TRUE(board.Start());
  board.Freeze(board.RestPosition());
  HaplyDevice dev(ParamsFor(board));
  EXPECT_FALSE(dev.Open());
  EXPECT_EQ(dev.error(), DeviceError::kNotSetUp);
  EXPECT_NE(dev.message().find("park the handle at rest"), std::string::npos) << dev.message();
  EXPECT_EQ(board.Observe().setups, 0u);
  // Parked: the reconnect sets it up, and the handle reads right once moved.
  ASSERT_TRUE(dev.Open()) << dev.message();
  EXPECT_EQ(board.Observe().setups, 1u);
  EXPECT_TRUE(board.Observe().setup_ok) << board.Observe().protocol_error;
  board.Freeze(board.RestPosition() + Eigen::Vector2d(0.01, 0.065));
  EXPECT_LT(PositionError(dev, board), 5e-4);
}

TEST(HaplyDriverStrictTest, DeviceId0IsRefusedWithItsReason) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start());
  HaplyParams p = ParamsFor(board);
  p.device_id = 0;
  HaplyDevice dev(p);
  EXPECT_FALSE(dev.Open());
  EXPECT_EQ(dev.error(), DeviceError::kPortFailed);
  EXPECT_NE(dev.message().find("device id 0 cannot be used"), std::string::npos) << dev.message();
  EXPECT_NE(dev.message().find("29 bytes"), std::string::npos) << dev.message();
  EXPECT_EQ(board.Observe().torque_packets, 0u);
}

// A force needing more than MAX_TORQUE on one motor (0.14 N*m, the other 0.05): what the motors apply is in
// the direction asked for, within 1 deg (the firmware's own clamp would cut one motor alone).
TEST(HaplyDriverStrictTest, AForceBeyondMaxTorqueOnOneMotorKeepsItsDirection) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start());
  const Eigen::Vector2d at(0.03, 0.1);
  board.Freeze(at);
  HaplyDevice dev(ParamsFor(board));
  ASSERT_TRUE(dev.Open()) << dev.message();
  Eigen::Vector2d q;
  ASSERT_TRUE(board.Inverse(at, &q));
  Eigen::Matrix2d J;
  ASSERT_TRUE(board.JacobianAt(q, &J));
  for (const Eigen::Vector2d& tau_wanted : {Eigen::Vector2d(0.14, 0.05), Eigen::Vector2d(-0.03, 0.15)}) {
    const Eigen::Vector2d f_P = J.transpose().inverse() * tau_wanted;
    dev.WriteForce(Eigen::Vector3d(-f_P.x(), -f_P.y(), 0.0));
    const std::uint64_t f0 = board.Observe().torque_packets;
    ASSERT_TRUE(WaitFor([&] { return board.Observe().torque_packets > f0 + 10; }, 4.0));
    const auto o = board.Observe();
    const Eigen::Vector2d f_applied = J.transpose().inverse() * o.tau_applied;
    const double deg =
        std::acos(std::clamp(f_applied.normalized().dot(f_P.normalized()), -1.0, 1.0)) * 180 / std::numbers::pi;
    EXPECT_LT(deg, 1.0) << "applied " << o.tau_applied.transpose() << " for " << tau_wanted.transpose();
    EXPECT_GT(f_applied.norm(), 0.8 * f_P.norm() * 0.123 / tau_wanted.cwiseAbs().maxCoeff());
  }
}

// Good frames per second with the board's answers `latency` late; *ticks_per_s: the I/O thread's ticks (a
// machine loaded by parallel builds starves the thread, and the board's, of whole periods).
double GoodFramesPerSecond(double latency, HaplyDevice** out_dev, FakeHaplyBoard* board, double* ticks_per_s) {
  HaplyParams p = ParamsFor(*board);
  p.answer_timeout = HaplyParams{}.answer_timeout;
  auto* dev = new HaplyDevice(p);
  *out_dev = dev;
  if (!dev->Open()) return -1;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const std::uint64_t g0 = dev->good_frames(), k0 = dev->frames();
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double rate = static_cast<double>(dev->good_frames() - g0) / s;
  *ticks_per_s = static_cast<double>(dev->frames() - k0) / s;
  std::printf("latency %.1f ms: %.0f good frames/s (ticks %llu, no fresh answer %llu, bad %llu)\n", latency * 1e3, rate,
              static_cast<unsigned long long>(dev->frames()), static_cast<unsigned long long>(dev->missed_answers()),
              static_cast<unsigned long long>(dev->bad_frames()));
  return rate;
}

// Answers `latency` late, the device with its default answer time-out (8 ms): no error and no bad frame, most
// ticks publish a fresh answer, and the I/O thread does not sit out the latency within its ticks (the median
// answer wait is under half a period: a driver that waits for each answer in its own tick would wait the
// latency every time, and lose ticks). The rate itself is the bench's (haptics_tick_bench): a loaded machine
// sets it here.
void ExpectLateAnswersUsed(double latency) {
  FakeHaplyConfig cfg;
  cfg.latency = latency;
  FakeHaplyBoard board(cfg);
  ASSERT_TRUE(board.Start());
  HaplyDevice* dev = nullptr;
  double ticks = 0;
  const double rate = GoodFramesPerSecond(cfg.latency, &dev, &board, &ticks);
  std::unique_ptr<HaplyDevice> own(dev);
  EXPECT_EQ(dev->error(), DeviceError::kNone) << dev->message();
  EXPECT_EQ(dev->bad_frames(), 0u) << "a late answer was counted bad";
  EXPECT_GE(rate, 0.8 * ticks) << "ticks without a fresh answer";
  dev->Close();  // the histograms are read with the I/O thread stopped
  EXPECT_LT(dev->answer_wait().Percentile(0.5), 0.5e-3);
}

TEST(HaplyDriverStrictTest, AnswersAMillisecondLateAreUsed) { ExpectLateAnswersUsed(0.001); }
TEST(HaplyDriverStrictTest, AnswersSixMillisecondsLateAreUsedNotErrors) { ExpectLateAnswersUsed(0.006); }

// In the servo loop, a board that answers 6 ms late stays the device (500 ticks on it); only one that stops
// answering falls back.
TEST(HaplyDriverStrictTest, TheServoLoopKeepsALateBoardAndDropsOnlyAStoppedOne) {
  FakeHaplyConfig cfg;
  cfg.latency = 0.006;
  FakeHaplyBoard board(cfg);
  ASSERT_TRUE(board.Start());
  HaplyParams p = ParamsFor(board);
  p.answer_timeout = HaplyParams{}.answer_timeout;
  HaplyDevice dev(p);
  ASSERT_TRUE(dev.Open()) << dev.message();
  MouseDevice mouse;
  ServoLoopConfig lc = StylusLoopConfig(dev);
  lc.start_device = DeviceKind::kHaply;
  ServoLoop loop(lc, ServoDevices{&mouse, nullptr, &dev});
  loop.Start(LoopClock::kDeviceScheduler);
  Snapshot s;
  ASSERT_TRUE(WaitFor([&] { return loop.ReadSnapshot(&s) && s.tick > 500; }, 20.0));
  EXPECT_EQ(s.device, DeviceKind::kHaply);
  EXPECT_EQ(dev.error(), DeviceError::kNone) << dev.message();
  board.SetFault(testing::FakeHaplyFault::kStall);
  ASSERT_TRUE(WaitFor([&] { return loop.ReadSnapshot(&s) && s.device == DeviceKind::kMouse; }, 8.0));
  loop.Stop();
  // The loop's own watchdog (no frame within its stall time) may switch before the device's I/O thread has
  // timed out its answer; the device then says it within its answer time-out.
  EXPECT_TRUE(WaitFor([&] { return dev.error() == DeviceError::kStalled; }, 2.0)) << ToString(dev.error());
}

// The datasheet's position resolution is one count's step at the handle, the largest over the box: checked
// against the stand-in's own kinematics (one count is 360 / 2440 deg of either motor).
TEST(HaplyDriverStrictTest, ThePositionResolutionIsTheLargestStepOfOneCountOverTheBox) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  HaplyParams p;
  const double count = 2.0 * std::numbers::pi / (0.5 * p.encoder_resolution[0]);
  double worst = 0.0;
  for (int i = 0; i <= 20; ++i) {
    for (int j = 0; j <= 20; ++j) {
      const Eigen::Vector2d at(0.019 - p.box.half_width + 2.0 * p.box.half_width * i / 20.0,
                               p.box.y_min + (p.box.y_max - p.box.y_min) * j / 20.0);
      Eigen::Vector2d q;
      Eigen::Matrix2d J;
      ASSERT_TRUE(board.Inverse(at, &q) && board.JacobianAt(q, &J)) << at.transpose();
      worst = std::max({worst, J.col(0).norm() * count, J.col(1).norm() * count});
    }
  }
  const double step = HaplyNominalInfo(p).position_resolution;
  EXPECT_NEAR(step, worst, 0.01 * worst);
  EXPECT_GT(step, 1.5e-4);  // coarser than the 0.1475 deg count on the 70 mm link alone
  EXPECT_LT(step, 4e-4);
}

// Held still by the hand with whole-count encoders (the firmware's), in the servo loop with its springs capped
// as the GUI's session caps them (the coupler at MaxSceneStiffness, the friction proxy's anchor spring at
// MaxSceneHoldStiffness): the force sent reverses (its dot product with the one before negative) in fewer
// than 1 % of the packets, at four points over the box. The hand is the stand-in's grip (150 N/m, 1.5 N*s/m
// on a 50 g handle), held at the point where the handle starts. With the anchor spring at MaxSceneStiffness
// (250 N/m at the hand, 0.045 N per count) runs at the same point either settled or fell into a relay: a
// count's force step moved the grip by a count, which switched the count back, and the force swung between
// two opposite vectors every 10-20 ms in 3-8 % of the packets.
TEST(HaplyDriverStrictTest, HeldStillWithWholeCountsTheForceRarelyReverses) {
  for (const Eigen::Vector2d& held : {Eigen::Vector2d(0.025, 0.095), Eigen::Vector2d(0.04, 0.11),
                                      Eigen::Vector2d(0.0, 0.075), Eigen::Vector2d(0.055, 0.085)}) {
    FakeHaplyConfig cfg;
    ASSERT_TRUE(cfg.quantize);
    cfg.hand = {{0.0, held}};
    cfg.start_P = held;
    FakeHaplyBoard board(cfg);
    ASSERT_TRUE(board.Start());
    HaplyDevice dev(ParamsFor(board));
    ASSERT_TRUE(dev.Open()) << dev.message();
    MouseDevice mouse;
    ServoLoopConfig lc = StylusLoopConfig(dev);
    lc.start_device = DeviceKind::kHaply;
    const double cap = MaxSceneStiffness(lc.stylus_mapping, dev.info());
    if (lc.sim.coupler.stiffness > cap) {
      lc.sim.coupler.damping *= cap / lc.sim.coupler.stiffness;
      lc.sim.coupler.stiffness = cap;
    }
    const double hold = MaxSceneHoldStiffness(lc.stylus_mapping, dev.info());
    ASSERT_LT(hold, cap);  // the count, not the stiffness rating, is what caps the hold here
    lc.sim.friction_stiffness = std::min(lc.sim.friction_stiffness, hold);
    ServoLoop loop(lc, ServoDevices{&mouse, nullptr, &dev});
    loop.Start(LoopClock::kDeviceScheduler);
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // settle
    const double t_from = board.Observe().t;
    std::this_thread::sleep_for(std::chrono::milliseconds(2500));
    loop.Stop();
    dev.Close();
    int packets = 0, reversed = 0;
    Eigen::Vector2d prev = Eigen::Vector2d::Zero();
    for (const auto& smp : board.Trace()) {
      if (smp.t < t_from) continue;
      Eigen::Vector2d q;
      Eigen::Matrix2d J;
      if (!board.Inverse(smp.p_PE, &q) || !board.JacobianAt(q, &J)) continue;
      const Eigen::Vector2d f = J.transpose().inverse() * smp.tau;
      if (packets > 0 && f.dot(prev) < 0) ++reversed;
      prev = f;
      ++packets;
    }
    // A loaded machine runs the I/O thread at 300-1000 ticks per second.
    ASSERT_GT(packets, 700);
    std::printf("held at (%.3f, %.3f): %d of %d packets reverse the force\n", held.x(), held.y(), reversed, packets);
    EXPECT_LT(reversed, packets / 100) << "held at " << held.transpose() << ": " << reversed << " of " << packets;
  }
}

// --- Zero torque when the process is told to end ------------------------------------------------------------

TEST(HaplyExitTest, TheExitStopWritesZeroAndEndsTheDevice) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start());
  board.Freeze({0.03, 0.1});
  HaplyDevice dev(ParamsFor(board));
  ASSERT_TRUE(dev.Open()) << dev.message();
  dev.WriteForce(Eigen::Vector3d(0.4, 0.3, 0.0));
  ASSERT_TRUE(WaitFor([&] { return board.Observe().tau.norm() > 0.0; }, 4.0));
  RunForceStops();
  EXPECT_EQ(dev.error(), DeviceError::kNotOpen);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the board reads what was written
  EXPECT_EQ(board.Observe().tau, Eigen::Vector2d::Zero());
  const std::uint64_t n = board.Observe().torque_packets;
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_EQ(board.Observe().torque_packets, n) << "torques written after the stop";
  dev.Close();
}

// A process with the Haply open and a force on it (tests/haptics/haply_exit_child.cpp) gets the signal:
// the board's last torque is zero, and the process ends by that signal.
void ExpectSignalEndsInZeroTorque(int sig) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start());
  board.Freeze({0.03, 0.1});
  const pid_t pid = fork();
  if (pid == 0) {
    execl(KINHAPTICS_HAPLY_EXIT_CHILD, KINHAPTICS_HAPLY_EXIT_CHILD, board.port().c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  ASSERT_GT(pid, 0);
  const bool pushing = WaitFor([&] { return board.Observe().tau.norm() > 1e-3; }, 8.0);
  kill(pid, sig);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(pushing) << "the child never rendered a force";
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "status " << status;
  // The child wrote its last packets before it ended; the board reads what is still in the pty.
  for (std::uint64_t n = board.Observe().torque_packets, again = 0; n != again; n = again) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    again = board.Observe().torque_packets;
  }
  EXPECT_EQ(board.Observe().tau, Eigen::Vector2d::Zero()) << board.Observe().tau.transpose();
}

TEST(HaplyExitTest, SigtermEndsInZeroTorque) { ExpectSignalEndsInZeroTorque(SIGTERM); }
TEST(HaplyExitTest, SigintEndsInZeroTorque) { ExpectSignalEndsInZeroTorque(SIGINT); }

}  // namespace
}  // namespace kinhaptics::haptics
