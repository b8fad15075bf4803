#pragma once
/// A stand-in Haply board for the tests: the board's side of the hAPI serial protocol on a pseudo-terminal
/// (openpty; the device under test opens port()), behaving as the Haply M0 board firmware V0.3.0
/// (Haply_M0_Firmware_V0_3 in HaplyHaptics/Haply-Arduino-Firmware-Versions, December 2018) does, and driving a
/// simulated pantograph handle: a point mass with viscous damping in the pantograph frame P, pushed by the
/// motor torques the board applies (F = J^-T tau) and, when a hand path is given, held by a scripted hand (a
/// spring-damper to a moving point).
///
/// What it does as the firmware does (the behaviour modelled, not its code):
/// - One command per byte stream position: a type byte, then its fields, read one byte at a time without
///   waiting (a byte not there yet reads as 0xff) except the floats, which it waits for (up to 1 s). A packet
///   split after its type byte therefore reads its id as 0xff, answers `ff`, and parses the rest of the
///   packet as commands of their own: the link loses sync.
/// - Reset (0) clears the owner id of every motor, encoder, sensor and PWM pin; the motors keep the last
///   torque (no watchdog: a reset does not zero them). Set-up (1) does the same, then takes the ports, the
///   direction bytes (in the order given), the sensors and PWM pins, and per encoder an offset and a
///   resolution: the encoder's count is set to trunc(offset * resolution / 2 / 360) wherever the shaft is
///   (the firmware counts at half the resolution). Neither is answered.
/// - Torques (2) are applied to the motors owned by the packet's id, each clamped on its own to MAX_TORQUE
///   (0.123 N*m) and quantised to the 10-bit PWM duty; the direction byte of each motor and encoder sets its
///   sign. The answer is the id, then a float per sensor and per encoder owned by the id (angle =
///   360 * count / (resolution / 2) degrees): 9 bytes for a 2DIY set up with that id, 1 byte before a set-up
///   or for another id (and the torque floats are then parsed as commands: zero floats are resets), 29 bytes
///   for id 0 (every unused sensor and pin is owned by id 0).
/// - The encoder counts are the shafts' own: they survive a reset and a reopen of the port; only a set-up
///   rewrites them.
/// Wiring assumed for the simulation (the firmware says nothing of it): direction byte 1 (CCW) turns a
/// positive torque into a positive motor angle torque and counts up with the angle; 0 reverses either.
/// Faults on demand: unplugged (the pty closed: EIO), end of file, garbage answers, answers cut into short
/// reads, a stalled board, another firmware, USB latency (answers leave a delay line late, in order).

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace kinhaptics::testing {

struct FakeHaplyHandPoint {
  double t = 0;                                   ///< board time since Start() [s]
  Eigen::Vector2d p_P = Eigen::Vector2d::Zero();  ///< where the hand is [m]
};

/// The firmware's torque limit per motor (MAX_TORQUE in Haply_M0_Firmware_V0_3.h) [N*m] and its PWM scale.
inline constexpr double kFakeHaplyMaxTorque = 0.123;
inline constexpr int kFakeHaplyPwmResolution = 1023;

struct FakeHaplyConfig {
  std::uint8_t device_id = 5;
  double proximal = 0.07, distal = 0.09, motor_spacing = 0.038;  ///< the pantograph [m]
  int port_of[2] = {2, 1};                                       ///< board port of motor / encoder (theta1, theta2)
  double encoder_offset_deg[2] = {168.0, 12.0};                  ///< the set-up the board expects (the angles at rest)
  double encoder_resolution[2] = {4880.0, 4880.0};
  double mass = 0.05;                    ///< handle (and links) mass at the handle [kg]
  double damping = 0.3;                  ///< viscous damping of the handle [N*s/m]
  double hand_stiffness = 150.0;         ///< the scripted hand's grip [N/m]
  double hand_damping = 1.5;             ///< [N*s/m]
  std::vector<FakeHaplyHandPoint> hand;  ///< linear between points, held after the last; empty: no hand
  Eigen::Vector2d start_P{0.019, 0.09};  ///< handle at Start() [m]
  /// The board was set up (with device_id, the expected ports, directions CCW and the offsets above) by an
  /// earlier session while the handle was parked at rest (the motor angles equal to the offsets), and has
  /// been moved since: its counts tell the handle's true pose. false: a board just powered, never set up.
  bool set_up_at_start = true;
  bool quantize = true;                ///< whole encoder counts (the firmware's); false: fractional counts (ideal)
  bool other_firmware = false;         ///< answer the set-up (5 bytes, as the hAPI's V0.1 board did) and frame
                                       ///< angles with a '+' instead of the id
  double answer_delay = 0.0;           ///< the board's own time to answer, during which it reads nothing [s]
  double latency = 0.0;                ///< each answer reaches the host this long after its packet: a delay line (USB
                                       ///< and scheduling), the board itself keeps up [s]
  bool hand_clock_from_setup = false;  ///< the hand's time starts at the host's first packet, not at Start()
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
  double t = 0;                                      ///< board time of the last answer [s]
  Eigen::Vector2d p_PE = Eigen::Vector2d::Zero();    ///< true handle position at the last answer [m]
  Eigen::Vector2d v_PE = Eigen::Vector2d::Zero();    ///< [m/s]
  Eigen::Vector2d q = Eigen::Vector2d::Zero();       ///< true motor angles (theta1, theta2) at the last answer [rad]
  Eigen::Vector2d hand_P = Eigen::Vector2d::Zero();  ///< where the hand was [m]
  Eigen::Vector2d tau = Eigen::Vector2d::Zero();     ///< last torques received (theta1, theta2), as sent [N*m]
  /// Last torques the motors apply (theta1, theta2): direction, per-motor clamp and PWM duty applied [N*m].
  Eigen::Vector2d tau_applied = Eigen::Vector2d::Zero();
  std::uint64_t resets = 0, setups = 0, torque_packets = 0, answers = 0;
  std::uint64_t short_answers = 0;               ///< answers of 1 byte (no set-up for the id) [-]
  std::uint64_t clamped = 0;                     ///< torque values above MAX_TORQUE received [-]
  std::uint64_t torque_packets_since_fault = 0;  ///< torque packets after the last SetFault (not kNone)
  Eigen::Vector2d tau_since_fault_max = Eigen::Vector2d::Zero();         ///< the largest |tau| of those [N*m]
  Eigen::Vector2d tau_last_since_fault = Eigen::Vector2d::Constant(-1);  ///< the last of them (-1: none)
  bool setup_ok = false;           ///< the motors and encoders are set up with the expected values
  std::uint8_t owner[2] = {0, 0};  ///< the id owning the motor of port 1, 2 (0: none)
  std::string protocol_error;      ///< first thing the board did not understand
};

/// One sample of the board's trace (every answer).
struct FakeHaplySample {
  double t = 0;
  Eigen::Vector2d hand_P, p_PE, tau;  ///< tau: as applied [N*m]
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
  /// The next n answers come `seconds` late (the board busy meanwhile), then back to normal.
  void LateBurst(int n, double seconds);
  /// Holds the handle still at p_P (no forces move it) until Release().
  void Freeze(const Eigen::Vector2d& p_P);
  void Release();
  FakeHaplyObserved Observe() const;
  /// Board time of the host's first packet (-1 before it) [s].
  double hand_t0() const {
    std::lock_guard<std::mutex> lock(mu_);
    return hand_t0_;
  }
  std::vector<FakeHaplySample> Trace() const;
  /// The handle at rest: the motor angles equal to the expected offsets.
  Eigen::Vector2d RestPosition() const;

  /// The board's own kinematics (independent of kinhaptics' five-bar): handle for motor angles (false when the
  /// links cannot close), motor angles for a handle point, and J = dp/dq by central differences.
  bool Forward(const Eigen::Vector2d& q, Eigen::Vector2d* p) const;
  bool Inverse(const Eigen::Vector2d& p, Eigen::Vector2d* q) const;
  bool JacobianAt(const Eigen::Vector2d& q, Eigen::Matrix2d* J) const;

 private:
  struct Port {
    int motor_owner = 0, encoder_owner = 0;  // firmware ids are chars; 0: none
    int motor_dir = 0, encoder_dir = 0;
    double res_half = 0;  // counts per turn as the firmware counts (resolution / 2)
    bool has_encoder = false;
    double count_base = 0;   // the count written at the set-up
    double shaft_base = 0;   // the shaft's own count then
    double duty_torque = 0;  // torque of the PWM duty held, signed as applied to the motor angle [N*m]
  };
  void Main();
  bool Pump(std::uint64_t wait_ns);                  // reads the pty into in_; false: the port is gone
  int ReadByte();                                    // the next byte, 0xff when none is there
  void ReadBytes(std::uint8_t* out, std::size_t n);  // waits up to 1 s; missing bytes are zero
  void RunCommand();
  void DoReset();
  void DoSetup();
  void DoTorques();
  void SendAnswer(const std::uint8_t* bytes, std::size_t n);
  void FlushDue();
  void Step(double t_now);
  double ShaftCount(int port) const;  // mu_ held
  Eigen::Vector2d HandAt(double t) const;
  double Now() const;
  int JointOfPort(int port) const { return cfg_.port_of[0] == port + 1 ? 0 : 1; }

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
  Port ports_[2];
  int pwm_owner_[14] = {};
  int sensor_owner_[5] = {};
  std::uint32_t rng_ = 12345;
  double hand_t0_ = -1;
  bool ended_ = false;
  // Bytes from the host not yet parsed (a ring), and answers waiting in the delay line.
  std::array<std::uint8_t, 4096> in_{};
  std::size_t in_head_ = 0, in_len_ = 0;
  struct Pending {
    std::uint64_t due_ns = 0;
    std::uint8_t bytes[32] = {};
    std::size_t n = 0;
  };
  std::array<Pending, 256> pending_{};
  std::size_t pending_head_ = 0, pending_len_ = 0;
};

}  // namespace kinhaptics::testing
