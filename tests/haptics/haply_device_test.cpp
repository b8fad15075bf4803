// Tests haply_device.cpp against the stand-in board (tests/haptics/fake_haply): the hAPI packets, the handle
// read through the pantograph kinematics, forces rendered as J^T F, every fault ending in zero torque (or the
// port closed) and the servo loop's fallback to the mouse with the reason, and port discovery.
#include "kinhaptics/haptics/haply_device.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "fake_haply.h"
#include "haply_rig.h"
#include "kinhaptics/haptics/force_envelope.h"
#include "kinhaptics/haptics/mouse_device.h"
#include "kinhaptics/haptics/servo_loop.h"

namespace kinhaptics::haptics {
namespace {

using testing::FakeHaplyBoard;
using testing::FakeHaplyConfig;
using testing::FakeHaplyFault;
using testing::ParamsFor;
using testing::StylusLoopConfig;

// The bounds: handle position to 0.1 mm, torques to 1e-6 N*m.
constexpr double kPositionTol = 1e-4;
constexpr double kTorqueTol = 1e-6;
// A fault must be seen well within this (stall_timeout is 50 ms; the rest is scheduling slack on a busy
// machine, and TSan).
constexpr double kFaultWait = 4.0;

bool WaitFor(const std::function<bool()>& ok, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (ok()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return ok();
}

// Waits up to kFaultWait for the loop's newest snapshot to satisfy done; *last keeps the newest one read.
bool WaitForSnapshot(ServoLoop& loop, Snapshot* last, const std::function<bool(const Snapshot&)>& done) {
  return WaitFor(
      [&] {
        Snapshot s;
        if (loop.ReadSnapshot(&s)) *last = s;
        return done(*last);
      },
      kFaultWait);
}

// The newest state once the device has completed `exchanges` more exchanges (each one begun after this call
// sent its torques and read a fresh answer; the state is published before the count moves).
DeviceState ReadAfterAnswers(HaplyDevice& dev, const FakeHaplyBoard& board, int exchanges) {
  (void)board;
  const std::uint64_t start = dev.frames();
  EXPECT_TRUE(WaitFor([&] { return dev.frames() >= start + static_cast<std::uint64_t>(exchanges) + 1; }, 4.0));
  DeviceState s;
  EXPECT_TRUE(dev.Read(&s));
  return s;
}

TEST(HaplyProtocolTest, FloatsAreLittleEndianIeeeSingles) {
  std::uint8_t b[4];
  PutHaplyFloat(1.0f, b);
  EXPECT_EQ(b[0], 0x00);
  EXPECT_EQ(b[1], 0x00);
  EXPECT_EQ(b[2], 0x80);
  EXPECT_EQ(b[3], 0x3f);
  PutHaplyFloat(-2.5f, b);
  EXPECT_EQ(GetHaplyFloat(b), -2.5f);
}

TEST(HaplyProtocolTest, SetupPacketCarriesPortsDirectionsAndEncoderParametersInPortOrder) {
  HaplyParams p;
  std::uint8_t b[64];
  const std::size_t n = EncodeHaplySetup(p, b, sizeof b);
  ASSERT_EQ(n, 26u);
  const std::uint8_t head[10] = {1, 5, 0x03, kHaplyCcw, kHaplyCcw, 0x03, kHaplyCcw, kHaplyCcw, 0, 0};
  for (int i = 0; i < 10; ++i) EXPECT_EQ(b[i], head[i]) << "byte " << i;
  // Port 1 carries motor / encoder 2 (offset 12 deg), port 2 motor / encoder 1 (168 deg).
  EXPECT_EQ(GetHaplyFloat(b + 10), 12.0f);
  EXPECT_EQ(GetHaplyFloat(b + 14), 4880.0f);
  EXPECT_EQ(GetHaplyFloat(b + 18), 168.0f);
  EXPECT_EQ(GetHaplyFloat(b + 22), 4880.0f);
  EXPECT_EQ(EncodeHaplySetup(p, b, 25), 0u);
}

TEST(HaplyProtocolTest, TorquesGoInPortOrderAndAnglesComeBackToTheirJoints) {
  HaplyParams p;
  std::uint8_t b[16];
  ASSERT_EQ(EncodeHaplyTorques(p, Eigen::Vector2d(0.1, -0.2), b, sizeof b), 10u);
  EXPECT_EQ(b[0], 2);
  EXPECT_EQ(b[1], 5);
  EXPECT_EQ(GetHaplyFloat(b + 2), -0.2f);  // port 1: motor 2
  EXPECT_EQ(GetHaplyFloat(b + 6), 0.1f);   // port 2: motor 1
  std::uint8_t a[9] = {5};
  PutHaplyFloat(12.0f, a + 1);
  PutHaplyFloat(168.0f, a + 5);
  Eigen::Vector2d q;
  ASSERT_TRUE(DecodeHaplyAngles(p, a, 9, &q));
  EXPECT_NEAR(q[0], 168.0 * M_PI / 180.0, 1e-6);
  EXPECT_NEAR(q[1], 12.0 * M_PI / 180.0, 1e-6);
}

TEST(HaplyProtocolTest, AnglesOfAnotherIdLengthOrNotFiniteAreRefused) {
  HaplyParams p;
  std::uint8_t a[10] = {5};
  PutHaplyFloat(12.0f, a + 1);
  PutHaplyFloat(168.0f, a + 5);
  Eigen::Vector2d q(7, 7);
  EXPECT_FALSE(DecodeHaplyAngles(p, a, 8, &q));
  EXPECT_FALSE(DecodeHaplyAngles(p, a, 10, &q));
  a[0] = 6;
  EXPECT_FALSE(DecodeHaplyAngles(p, a, 9, &q));
  a[0] = 5;
  PutHaplyFloat(NAN, a + 1);
  EXPECT_FALSE(DecodeHaplyAngles(p, a, 9, &q));
  PutHaplyFloat(1e6f, a + 1);
  EXPECT_FALSE(DecodeHaplyAngles(p, a, 9, &q));
  EXPECT_EQ(q, Eigen::Vector2d(7, 7));
}

// A board set up before (the stand-in's default: by an earlier session, the handle parked at rest) is probed
// with zero torque and left as it is: no reset, no set-up (either would rewrite the encoder counts).
TEST(HaplyDeviceTest, OpensASetUpBoardWithoutResettingItAndReportsItsEnvelope) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start()) << board.error();
  HaplyDevice dev(ParamsFor(board));
  ASSERT_TRUE(dev.Open()) << dev.message();
  const auto o = board.Observe();
  EXPECT_EQ(o.resets, 0u);
  EXPECT_EQ(o.setups, 0u);
  EXPECT_GE(o.torque_packets, 1u);  // the probe (and the I/O thread's first ones, no force asked yet)
  EXPECT_EQ(o.tau, Eigen::Vector2d::Zero());
  EXPECT_TRUE(o.setup_ok) << o.protocol_error;
  EXPECT_TRUE(o.protocol_error.empty()) << o.protocol_error;
  EXPECT_EQ(dev.error(), DeviceError::kNone);
  EXPECT_NE(dev.message().find("set up before"), std::string::npos) << dev.message();
  EXPECT_GT(dev.info().max_continuous_force, 0.0);
  // The firmware holds any torque up to MAX_TORQUE with no time limit: one limit for both.
  EXPECT_DOUBLE_EQ(dev.info().max_peak_force, dev.info().max_continuous_force);
  EXPECT_NEAR(dev.info().workspace[0], 0.10, 1e-12);
  EXPECT_NEAR(dev.info().workspace[1], 0.06, 1e-12);
  EXPECT_TRUE(dev.info().renders_force);
  dev.Close();
  EXPECT_FALSE(dev.port_open());
}

// The Haply's envelope (a ForceEnvelope, from its datasheet): the motors' torque limits through J
// over the box, its own stiffness; not the Touch's that a device without forces on record borrows.
TEST(HaplyDeviceTest, ItsForceEnvelopeIsTheMotorTorquesThroughJ) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start());
  HaplyDevice dev(ParamsFor(board));
  ASSERT_TRUE(dev.Open()) << dev.message();
  const ForceEnvelope e = EnvelopeOf(dev.info());
  const mechanisms::FiveBar fb = PantographAsFiveBar(PantographGeometry{});
  EXPECT_DOUBLE_EQ(e.continuous_force, PantographForceLimit(fb, PantographBox{}, 0.123));
  EXPECT_DOUBLE_EQ(e.peak_force, PantographForceLimit(fb, PantographBox{}, 0.123));
  // Measured against the firmware's per-motor clamp, the old 0.156 N*m peak (2.09 N) was 1.65 N.
  EXPECT_GT(e.peak_force, 1.5);
  EXPECT_LT(e.peak_force, 1.8);
  EXPECT_DOUBLE_EQ(e.stiffness, dev.params().max_stiffness);
  EXPECT_NE(e.continuous_force, TouchEnvelope().continuous_force);
  EXPECT_FALSE(Validate(e).has_value());
}

TEST(HaplyDeviceTest, HandleReadThroughThePantographMatchesTheBoardsTruePositionTo0p1mm) {
  FakeHaplyConfig cfg;
  cfg.quantize = false;  // ideal encoders: the kinematics alone
  FakeHaplyBoard board(cfg);
  ASSERT_TRUE(board.Start());
  HaplyDevice dev(ParamsFor(board));
  ASSERT_TRUE(dev.Open()) << dev.message();
  const PantographBox box;
  double worst = 0;
  for (int i = 0; i <= 4; ++i) {
    for (int j = 0; j <= 4; ++j) {
      const Eigen::Vector2d p(0.019 - box.half_width + 2 * box.half_width * i / 4.0,
                              box.y_min + (box.y_max - box.y_min) * j / 4.0);
      board.Freeze(p);
      const DeviceState s = ReadAfterAnswers(dev, board, 3);
      const Eigen::Vector2d truth_D = PantographToDevice(board.Observe().p_PE);
      worst = std::max(worst, (s.p_D.head<2>() - truth_D).norm());
      EXPECT_EQ(s.p_D.z(), 0.0);
      EXPECT_EQ(s.buttons & 1u, 1u);
    }
  }
  EXPECT_LT(worst, kPositionTol);
}

TEST(HaplyDeviceTest, EncodersInWholeCountsStayWithinTheirQuantisation) {
  FakeHaplyConfig cfg;
  cfg.quantize = true;
  FakeHaplyBoard board(cfg);
  ASSERT_TRUE(board.Start());
  HaplyDevice dev(ParamsFor(board));
  ASSERT_TRUE(dev.Open()) << dev.message();
  board.Freeze({0.03, 0.1});
  const DeviceState s = ReadAfterAnswers(dev, board, 3);
  const auto o = board.Observe();
  Eigen::Matrix2d J;
  ASSERT_TRUE(board.JacobianAt(o.q, &J));
  // Two counts (360 / 2440 deg each) on each encoder, through J: the offset written at the set-up is cut to a
  // whole count, and the shaft's position within its count is unknown.
  const double two_counts = 2.0 * 2 * M_PI / 2440.0;
  const double bound = (J.cwiseAbs() * Eigen::Vector2d::Constant(two_counts)).norm();
  EXPECT_LT((s.p_D.head<2>() - PantographToDevice(o.p_PE)).norm(), bound + 1e-9);
}

TEST(HaplyDeviceTest, ForceAskedForIsRenderedAsJTransposeFTo1eMinus6) {
  FakeHaplyConfig cfg;
  cfg.quantize = false;  // J at the true pose
  FakeHaplyBoard board(cfg);
  ASSERT_TRUE(board.Start());
  HaplyDevice dev(ParamsFor(board));
  ASSERT_TRUE(dev.Open()) << dev.message();
  const Eigen::Vector2d points[] = {{0.019, 0.09}, {-0.02, 0.07}, {0.06, 0.11}};
  const Eigen::Vector3d forces[] = {{0.3, -0.2, 0.0}, {-0.5, 0.1, 0.0}, {0.05, 0.6, 0.0}};
  for (int k = 0; k < 3; ++k) {
    board.Freeze(points[k]);
    ReadAfterAnswers(dev, board, 3);
    ASSERT_TRUE(dev.WriteForce(forces[k]));
    ReadAfterAnswers(dev, board, 3);
    const auto o = board.Observe();
    Eigen::Matrix2d J;
    ASSERT_TRUE(board.JacobianAt(o.q, &J));
    const Eigen::Vector2d expected = J.transpose() * DeviceToPantograph(forces[k].head<2>());
    EXPECT_LT((o.tau - expected).cwiseAbs().maxCoeff(), kTorqueTol)
        << "at " << points[k].transpose() << ": sent " << o.tau.transpose() << ", J^T F " << expected.transpose();
  }
}

TEST(HaplyDeviceTest, TorquesAreScaledTogetherToThePeakAndNonFiniteForceSendsZero) {
  FakeHaplyConfig cfg;
  cfg.quantize = false;
  FakeHaplyBoard board(cfg);
  ASSERT_TRUE(board.Start());
  HaplyDevice dev(ParamsFor(board));
  ASSERT_TRUE(dev.Open()) << dev.message();
  board.Freeze({0.019, 0.09});
  ReadAfterAnswers(dev, board, 3);
  const Eigen::Vector3d huge(40.0, 25.0, 0.0);
  dev.WriteForce(huge);
  ReadAfterAnswers(dev, board, 3);
  auto o = board.Observe();
  EXPECT_NEAR(o.tau.cwiseAbs().maxCoeff(), 0.123, 1e-6);
  EXPECT_LE(o.tau.cwiseAbs().maxCoeff(), 0.123);
  EXPECT_EQ(o.clamped, 0u) << "the firmware had to clamp a motor";
  Eigen::Matrix2d J;
  ASSERT_TRUE(board.JacobianAt(o.q, &J));
  const Eigen::Vector2d direction = J.transpose() * DeviceToPantograph(huge.head<2>());
  EXPECT_NEAR(o.tau.normalized().dot(direction.normalized()), 1.0, 1e-6) << "the scaled torques changed direction";
  dev.WriteForce(Eigen::Vector3d(NAN, 0.1, 0.0));
  ReadAfterAnswers(dev, board, 3);
  o = board.Observe();
  EXPECT_EQ(o.tau, Eigen::Vector2d::Zero());
}

TEST(HaplyDeviceTest, AnswersCutIntoShortReadsArePutTogether) {
  FakeHaplyConfig cfg;
  cfg.quantize = false;
  FakeHaplyBoard board(cfg);
  ASSERT_TRUE(board.Start());
  HaplyParams p = ParamsFor(board);
  // 4 pieces 150 us apart take 0.45 ms, more on a busy machine: slow exchanges with a long answer time-out.
  p.rate_hz = 100;
  p.answer_timeout = 0.02;
  p.stall_timeout = 0.5;
  HaplyDevice dev(p);
  ASSERT_TRUE(dev.Open()) << dev.message();
  board.Freeze({0.0, 0.08});
  board.SetFault(FakeHaplyFault::kShortReads);
  const std::uint64_t frames0 = dev.frames();
  const DeviceState s = ReadAfterAnswers(dev, board, 20);
  EXPECT_EQ(dev.error(), DeviceError::kNone) << dev.message();
  EXPECT_LT((s.p_D.head<2>() - PantographToDevice(board.Observe().p_PE)).norm(), kPositionTol);
  // Every frame came in pieces; a piece held up past the 20 ms time-out by a starved thread is the only
  // way one can go bad here: at most one exchange in ten.
  EXPECT_LE(10 * dev.bad_frames(), dev.frames() - frames0) << dev.bad_frames() << " bad";
}

TEST(HaplyDeviceTest, AShortBurstOfGarbageIsCountedAndSurvived) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start());
  HaplyDevice dev(ParamsFor(board));
  ASSERT_TRUE(dev.Open()) << dev.message();
  board.GarbageBurst(3);
  ReadAfterAnswers(dev, board, 30);
  EXPECT_EQ(dev.error(), DeviceError::kNone) << dev.message();
  // At least the first; garbage that comes while the line is drained after it goes with the drain.
  EXPECT_GE(dev.bad_frames(), 1u);
}

// After a bad answer the next exchange first listens until the line is quiet (half an answer time-out): a wait
// on the board, measured apart (resync_wait) and not in the exchange's own time, which the servo budget is of.
TEST(HaplyDeviceTest, TheListeningAfterABadAnswerIsAWaitMeasuredApart) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start());
  HaplyParams p = ParamsFor(board);
  p.answer_timeout = 0.02;  // quiet after 10 ms: far above any exchange's own time
  HaplyDevice dev(p);
  ASSERT_TRUE(dev.Open()) << dev.message();
  board.GarbageBurst(3);
  ReadAfterAnswers(dev, board, 30);
  EXPECT_EQ(dev.error(), DeviceError::kNone) << dev.message();
  dev.Close();  // the histograms are read with the I/O thread stopped
  ASSERT_GE(dev.bad_frames(), 1u);
  const DurationHistogram& resync = dev.resync_wait();
  EXPECT_GE(resync.count(), dev.bad_frames());  // one per exchange after a bad one
  EXPECT_LE(resync.count(), dev.bad_frames() + dev.missed_answers());
  EXPECT_GE(resync.Percentile(0.5), 0.5 * p.answer_timeout - 1e-3);
  // Not in the exchange's own time: with it, the top three exchanges (or more) would take 10 ms or more.
  EXPECT_EQ(dev.exchange_compute().count(), dev.exchange_own().count());
  EXPECT_LT(dev.exchange_own().Percentile(1.0 - 2.0 / static_cast<double>(dev.exchange_own().count())), 0.009);
}

// Answers arriving after the time-out (a board or host held up): counted as bad, then the line is let go
// quiet and the frames line up again (no late answer shifts the ones after it).
TEST(HaplyDeviceTest, LateAnswersAreDroppedAndTheFramesLineUpAgain) {
  FakeHaplyConfig cfg;
  cfg.quantize = false;
  FakeHaplyBoard board(cfg);
  ASSERT_TRUE(board.Start());
  HaplyParams p = ParamsFor(board);
  p.answer_timeout = 0.004;
  HaplyDevice dev(p);
  ASSERT_TRUE(dev.Open()) << dev.message();
  board.Freeze({0.03, 0.1});
  ReadAfterAnswers(dev, board, 5);
  board.LateBurst(3, 0.010);
  ASSERT_TRUE(WaitFor([&] { return dev.bad_frames() + dev.missed_answers() >= 1; }, 4.0));
  ReadAfterAnswers(dev, board, 30);
  const std::uint64_t bad = dev.bad_frames();
  const DeviceState s = ReadAfterAnswers(dev, board, 50);
  EXPECT_EQ(dev.error(), DeviceError::kNone) << dev.message();
  EXPECT_LE(dev.bad_frames(), bad + 2) << "the frames did not line up again";
  EXPECT_LT((s.p_D.head<2>() - PantographToDevice(board.Observe().p_PE)).norm(), kPositionTol);
}

// Each fault: the device reports it, Read and WriteForce refuse, and the last torques the board got after
// the fault are zero (or the port is gone); never a crash or a hang.
void ExpectFaultEndsInZeroTorque(FakeHaplyFault fault, DeviceError expected, bool port_still_there, const char* said) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start());
  HaplyDevice dev(ParamsFor(board));
  ASSERT_TRUE(dev.Open()) << dev.message();
  board.Freeze({0.019, 0.09});
  dev.WriteForce(Eigen::Vector3d(0.4, 0.3, 0.0));
  ReadAfterAnswers(dev, board, 5);
  ASSERT_GT(board.Observe().tau.norm(), 0.0);
  board.SetFault(fault);
  ASSERT_TRUE(WaitFor([&] { return dev.error() != DeviceError::kNone; }, kFaultWait)) << "fault not seen";
  EXPECT_EQ(dev.error(), expected) << dev.message();
  DeviceState s;
  EXPECT_FALSE(dev.Read(&s));
  EXPECT_FALSE(dev.WriteForce(Eigen::Vector3d(1, 1, 0)));
  if (port_still_there) {
    // The zero packet was written before the fault was reported; the board reads it a moment later.
    EXPECT_TRUE(WaitFor([&] { return board.Observe().tau_last_since_fault == Eigen::Vector2d::Zero(); }, 0.5))
        << "the last torques were not zero: " << board.Observe().tau_last_since_fault.transpose();
    const std::uint64_t seen = board.Observe().torque_packets_since_fault;
    EXPECT_GE(seen, 1u);
    // Nothing but that after the fault: the I/O thread has stopped.
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    EXPECT_EQ(board.Observe().torque_packets_since_fault, seen);
  }
  EXPECT_NE(dev.message().find(said), std::string::npos) << dev.message();
  dev.Close();
  EXPECT_FALSE(dev.port_open());
}

// A hung-up tty (its pty master closed, or a USB serial device unplugged) reads as end of file and writes
// fail with EIO: either is "unplugged".
TEST(HaplyDeviceTest, UnpluggedEndsTheDevice) {
  ExpectFaultEndsInZeroTorque(FakeHaplyFault::kUnplug, DeviceError::kUnplugged, false, "the port");
}
TEST(HaplyDeviceTest, EndOfFileEndsTheDevice) {
  ExpectFaultEndsInZeroTorque(FakeHaplyFault::kEof, DeviceError::kUnplugged, true, "end of file on the port");
}
TEST(HaplyDeviceTest, GarbageInARowEndsInZeroTorque) {
  ExpectFaultEndsInZeroTorque(FakeHaplyFault::kGarbage, DeviceError::kGarbage, true,
                              "answers in a row that do not decode");
}
TEST(HaplyDeviceTest, StalledBoardEndsInZeroTorque) {
  ExpectFaultEndsInZeroTorque(FakeHaplyFault::kStall, DeviceError::kStalled, true, "no good answer for");
}

TEST(HaplyDeviceTest, AnotherFirmwareIsRefusedAtOpenWithZeroTorque) {
  FakeHaplyConfig cfg;
  cfg.other_firmware = true;
  FakeHaplyBoard board(cfg);
  ASSERT_TRUE(board.Start());
  HaplyDevice dev(ParamsFor(board));
  EXPECT_FALSE(dev.Open());
  EXPECT_EQ(dev.error(), DeviceError::kWrongFirmware);
  EXPECT_NE(dev.message().find("9 bytes led by 0x2b"), std::string::npos) << dev.message();
  EXPECT_NE(dev.message().find("another firmware"), std::string::npos) << dev.message();
  EXPECT_FALSE(dev.port_open());
  const auto o = board.Observe();
  EXPECT_EQ(o.tau, Eigen::Vector2d::Zero());
}

TEST(HaplyDeviceTest, MissingOrNonSerialPortIsAClearError) {
  HaplyParams p;
  p.port = "/nonexistent/ttyACM9";
  HaplyDevice dev(p);
  EXPECT_FALSE(dev.Open());
  EXPECT_EQ(dev.error(), DeviceError::kPortFailed);
  EXPECT_NE(dev.message().find("/nonexistent/ttyACM9: cannot open"), std::string::npos) << dev.message();
  p.port = "/dev/null";
  HaplyDevice null_dev(p);
  EXPECT_FALSE(null_dev.Open());
  EXPECT_NE(null_dev.message().find("not a serial port"), std::string::npos) << null_dev.message();
}

TEST(HaplyDeviceTest, ABoardThatNeverAnswersFailsOpenWithoutHanging) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start());
  board.SetFault(FakeHaplyFault::kStall);
  HaplyDevice dev(ParamsFor(board));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(dev.Open());
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  EXPECT_EQ(dev.error(), DeviceError::kStalled) << dev.message();
}

// The servo loop with the Haply in the force-device slot: the loop ticks on it, and when the board is
// unplugged it falls back to the mouse with zero force and the reason in its notice (the GUI's banner).
TEST(HaplyDeviceTest, ServoLoopFallsBackToTheMouseWithTheReasonWhenUnplugged) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start());
  HaplyDevice dev(ParamsFor(board));
  ASSERT_TRUE(dev.Open()) << dev.message();
  MouseDevice mouse;
  ServoLoop loop(StylusLoopConfig(dev), ServoDevices{&mouse, nullptr, &dev});
  loop.Start();
  Snapshot last;
  ASSERT_TRUE(WaitForSnapshot(loop, &last, [](const Snapshot& s) {
    return s.tick > 200 && s.device == DeviceKind::kHaply && s.engaged;  // named by its own kind
  }));
  board.SetFault(FakeHaplyFault::kUnplug);
  ASSERT_TRUE(WaitForSnapshot(loop, &last, [](const Snapshot& s) { return s.device == DeviceKind::kMouse; }));
  loop.Stop();
  EXPECT_EQ(last.notice, Notice::kDeviceError);
  EXPECT_NE(std::string(last.message).find("unplugged"), std::string::npos) << last.message;
  EXPECT_EQ(std::string(last.message).rfind("haply: ", 0), 0u) << last.message;  // the banner names the device
  EXPECT_EQ(last.f_D_sent, Eigen::Vector3d::Zero());
}

// The servo tick inside the Haply's I/O thread (LoopClock::kDeviceScheduler): ticks run, and a stalled board
// hands them back to the loop's own clock on the mouse.
TEST(HaplyDeviceTest, ServoTickRunsInsideTheExchangeAndAStallHandsItBack) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start());
  HaplyDevice dev(ParamsFor(board));
  ASSERT_TRUE(dev.Open()) << dev.message();
  MouseDevice mouse;
  ServoLoopConfig cfg = StylusLoopConfig(dev);
  cfg.start_device = DeviceKind::kHaply;  // selected by its own kind: the force-device slot
  ServoLoop loop(cfg, ServoDevices{&mouse, nullptr, &dev});
  loop.Start(LoopClock::kDeviceScheduler);
  Snapshot last;
  ASSERT_TRUE(WaitForSnapshot(loop, &last, [](const Snapshot& s) { return s.tick > 200; }));
  EXPECT_EQ(last.clock, LoopClock::kDeviceScheduler);
  EXPECT_EQ(last.device, DeviceKind::kHaply);
  board.SetFault(FakeHaplyFault::kStall);
  ASSERT_TRUE(WaitForSnapshot(loop, &last, [](const Snapshot& s) { return s.device == DeviceKind::kMouse; }));
  const std::uint64_t tick = last.tick;
  ASSERT_TRUE(WaitForSnapshot(loop, &last, [&](const Snapshot& s) { return s.tick > tick + 100; }))
      << "the loop did not carry on on its own clock";
  loop.Stop();
  EXPECT_EQ(board.Observe().tau_last_since_fault, Eigen::Vector2d::Zero());
}

// Each exchange's time outside the answer wait is split into the serial syscalls (the kernel's part), the
// frame hook (the servo tick run inside the exchange) and the driver's own work; every exchange is in each.
TEST(HaplyDeviceTest, ExchangeTimeSplitsIntoSyscallsTickAndOwnWork) {
  FakeHaplyBoard board(FakeHaplyConfig{});
  ASSERT_TRUE(board.Start());
  HaplyDevice dev(ParamsFor(board));
  ASSERT_TRUE(dev.Open()) << dev.message();
  {
    MouseDevice mouse;
    ServoLoopConfig cfg = StylusLoopConfig(dev);  // not a stall test
    cfg.start_device = DeviceKind::kHaply;
    ServoLoop loop(cfg, ServoDevices{&mouse, nullptr, &dev});
    loop.Start(LoopClock::kDeviceScheduler);
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(kFaultWait);
    Snapshot s;
    while (!(loop.ReadSnapshot(&s) && s.tick > 300) && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    loop.Stop();
  }
  dev.Close();  // the histograms are read with the I/O thread stopped
  const DurationHistogram& all = dev.exchange_compute();
  ASSERT_GT(all.count(), 300u);
  EXPECT_EQ(dev.exchange_syscalls().count(), all.count());
  EXPECT_EQ(dev.exchange_hook().count(), all.count());
  EXPECT_EQ(dev.exchange_own().count(), all.count());
  EXPECT_GT(dev.exchange_syscalls().Percentile(0.5), 0.0);  // a read and a write each exchange
  EXPECT_GT(dev.exchange_hook().Percentile(0.5), 0.0);      // the servo tick ran inside the exchange
  EXPECT_GE(dev.exchange_own().Percentile(0.5), 0.0);
  // The parts are disjoint pieces of the whole (1 us bins).
  EXPECT_LE(dev.exchange_hook().Percentile(0.5), all.Percentile(0.5) + 1e-6);
  EXPECT_LE(dev.exchange_syscalls().Percentile(0.5), all.Percentile(0.5) + 1e-6);
}

TEST(HaplyPortsTest, KnownUsbIdsFromSysfsElseEveryTtyAcm) {
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / ("haply_ports_" + std::to_string(getpid()));
  fs::remove_all(root);
  auto make_tty = [&](const std::string& name, const std::string& vid, const std::string& pid) {
    const fs::path usb = root / "sys" / ("usb-" + name);
    fs::create_directories(usb / "iface");
    std::ofstream(usb / "idVendor") << vid << "\n";
    std::ofstream(usb / "idProduct") << pid << "\n";
    fs::create_directories(root / "sys" / "class" / name);
    fs::create_directory_symlink(usb / "iface", root / "sys" / "class" / name / "device");
  };
  make_tty("ttyACM1", "2341", "804d");  // an Arduino Zero-class board: listed
  make_tty("ttyACM0", "0403", "6001");  // an FTDI adapter: not
  make_tty("ttyACM2", "03eb", "2404");  // listed
  fs::create_directories(root / "dev");
  auto ports = FindHaplyPorts((root / "sys" / "class").string(), (root / "dev").string());
  ASSERT_EQ(ports.size(), 2u);
  EXPECT_EQ(ports[0].path, (root / "dev" / "ttyACM1").string());
  EXPECT_EQ(ports[0].usb_id, "2341:804d");
  EXPECT_TRUE(ports[0].known_board);
  EXPECT_EQ(ports[1].path, (root / "dev" / "ttyACM2").string());
  // No USB ids in sysfs at all: every ttyACM* under dev.
  fs::remove_all(root / "sys");
  fs::create_directories(root / "sys" / "class" / "ttyS0");
  std::ofstream(root / "dev" / "ttyACM3");
  std::ofstream(root / "dev" / "ttyACM0");
  std::ofstream(root / "dev" / "ttyUSB0");
  ports = FindHaplyPorts((root / "sys" / "class").string(), (root / "dev").string());
  ASSERT_EQ(ports.size(), 2u);
  EXPECT_EQ(ports[0].path, (root / "dev" / "ttyACM0").string());
  EXPECT_EQ(ports[1].path, (root / "dev" / "ttyACM3").string());
  EXPECT_FALSE(ports[0].known_board);
  fs::remove_all(root);
}

}  // namespace
}  // namespace kinhaptics::haptics
