#pragma once
/// A stand-in Haply board for the tests: the board's side of the hAPI serial protocol on a pseudo-terminal
/// (openpty; the device under test opens port()), driving a simulated pantograph handle: a point mass with
/// viscous damping in the pantograph frame P, pushed by the motor torques it receives (F = J^-T tau) and,
/// when a hand path is given, held by a scripted hand (a spring-damper to a moving point). It answers each
/// torque packet with the encoder angles of the handle's true position, worked out by its own inverse
/// kinematics (ideal encoders unless quantize is set). Faults on demand: unplugged (the pty closed: EIO),
/// end of file, garbage answers, answers cut into short reads, a stalled board, another firmware.

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace kinhaptics::testing {

struct FakeHaplyHandPoint {
  double t = 0;                                  ///< board time since Start() [s]
  Eigen::Vector2d p_P = Eigen::Vector2d::Zero(); ///< where the hand is [m]
};

struct FakeHaplyConfig {
  std::uint8_t device_id = 5;
  double proximal = 0.07, distal = 0.09, motor_spacing = 0.038;  ///< the pantograph [m]
  int port_of[2] = {2, 1};                       ///< board port of motor / encoder (theta1, theta2)
  double encoder_offset_deg[2] = {168.0, 12.0};  ///< the set-up the board expects
  double encoder_resolution[2] = {4880.0, 4880.0};
  double mass = 0.05;        ///< handle (and links) mass at the handle [kg]
  double damping = 0.3;      ///< viscous damping of the handle [N*s/m]
  double hand_stiffness = 150.0;  ///< the scripted hand's grip [N/m]
  double hand_damping = 1.5;      ///< [N*s/m]
  std::vector<FakeHaplyHandPoint> hand;  ///< linear between points, held after the last; empty: no hand
  Eigen::Vector2d start_P{0.019, 0.09};  ///< handle at Start() [m]
  bool quantize = false;     ///< report angles in whole counts of resolution / 2 (the firmware's encoder rate)
  bool other_firmware = false;  ///< answer the set-up (5 bytes, as the hAPI's V0.1 board did) and frame
                                ///< angles with a '+' instead of the id
  double answer_delay = 0.0; ///< the board's own latency before it answers [s]
  bool hand_clock_from_setup = false;  ///< the hand's time starts at the first set-up, not at Start()
};

enum class FakeHaplyFault : std::uint8_t {
  kNone,
  kUnplug,      ///< close the pty: the host's reads and writes fail with EIO
  kEof,         ///< the line ends: the host's read returns 0 (end of file)
  kGarbage,     ///< answer with 9 random bytes not led by the id
  kShortReads,  ///< answer in 4 pieces, 150 us apart (not a fault: the host must put the frame together)
  kStall,       ///< keep reading, never answer
};

/// What the board has seen and where its handle is.
struct FakeHaplyObserved {
  double t = 0;                                   ///< board time of the last answer [s]
  Eigen::Vector2d p_PE = Eigen::Vector2d::Zero(); ///< true handle position at the last answer [m]
  Eigen::Vector2d v_PE = Eigen::Vector2d::Zero(); ///< [m/s]
  Eigen::Vector2d q = Eigen::Vector2d::Zero();    ///< true motor angles (theta1, theta2) at the last answer [rad]
  Eigen::Vector2d hand_P = Eigen::Vector2d::Zero();  ///< where the hand was [m]
  Eigen::Vector2d tau = Eigen::Vector2d::Zero();  ///< last torques received (theta1, theta2) [N*m]
  std::uint64_t resets = 0, setups = 0, torque_packets = 0, answers = 0;
  std::uint64_t torque_packets_since_fault = 0;   ///< torque packets after the last SetFault (not kNone)
  Eigen::Vector2d tau_since_fault_max = Eigen::Vector2d::Zero();  ///< the largest |tau| of those [N*m]
  Eigen::Vector2d tau_last_since_fault = Eigen::Vector2d::Constant(-1);  ///< the last of them (-1: none)
  bool setup_ok = false;
  std::string protocol_error;                     ///< first thing the board did not understand
};

/// One sample of the board's trace (every answer).
struct FakeHaplySample {
  double t = 0;
  Eigen::Vector2d hand_P, p_PE, tau;
};

class FakeHaplyBoard {
 public:
  explicit FakeHaplyBoard(const FakeHaplyConfig& config);
  ~FakeHaplyBoard();
  FakeHaplyBoard(const FakeHaplyBoard&) = delete;
  FakeHaplyBoard& operator=(const FakeHaplyBoard&) = delete;

  /// Opens the pty and starts the board's thread; false (with error()) when openpty fails.
  bool Start();
  void Stop();
  const std::string& port() const { return port_; }
  const std::string& error() const { return error_; }

  void SetFault(FakeHaplyFault f);
  /// The next n answers are garbage, then back to normal.
  void GarbageBurst(int n);
  /// The next n answers come `seconds` late, then back to normal.
  void LateBurst(int n, double seconds);
  /// Holds the handle still at p_P (no forces move it) until Release().
  void Freeze(const Eigen::Vector2d& p_P);
  void Release();
  FakeHaplyObserved Observe() const;
  /// Board time of the first set-up (-1 before it) [s].
  double hand_t0() const {
    std::lock_guard<std::mutex> lock(mu_);
    return hand_t0_;
  }
  std::vector<FakeHaplySample> Trace() const;

  /// The board's own kinematics (independent of kinhaptics' five-bar): handle for motor angles (nullopt-like:
  /// false when the links cannot close), motor angles for a handle point, and J = dp/dq by central differences.
  bool Forward(const Eigen::Vector2d& q, Eigen::Vector2d* p) const;
  bool Inverse(const Eigen::Vector2d& p, Eigen::Vector2d* q) const;
  bool JacobianAt(const Eigen::Vector2d& q, Eigen::Matrix2d* J) const;

 private:
  void Main();
  void Handle(const std::uint8_t* pkt, std::size_t n);
  void Step(double t_now);
  void Answer();
  Eigen::Vector2d HandAt(double t) const;
  double Now() const;
  std::size_t PacketLength(const std::uint8_t* buf, std::size_t n) const;  // 0: need more bytes

  FakeHaplyConfig cfg_;
  std::string port_, error_;
  int master_ = -1, slave_ = -1;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<FakeHaplyFault> fault_{FakeHaplyFault::kNone};
  std::atomic<int> garbage_left_{0};
  std::atomic<int> late_left_{0};
  std::atomic<double> late_s_{0.0};
  std::uint64_t start_ns_ = 0;
  mutable std::mutex mu_;
  FakeHaplyObserved obs_;
  std::vector<FakeHaplySample> trace_;
  Eigen::Vector2d p_, v_;
  double t_sim_ = 0;
  bool frozen_ = false;
  int motors_ = 0;  // set by the set-up
  std::uint32_t rng_ = 12345;
  double hand_t0_ = -1;  // board time of the first set-up (hand_clock_from_setup)
};

}  // namespace kinhaptics::testing
