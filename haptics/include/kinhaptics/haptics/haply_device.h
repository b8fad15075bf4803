#pragma once
/// The Haply 2DIY pantograph over its USB serial port, speaking the hAPI's board protocol as the Haply M0
/// board firmware V0.3.0 (Haply_M0_Firmware_V0_3.ino / .h in HaplyHaptics/Haply-Arduino-Firmware-Versions,
/// December 2018) reads it and the hAPI's Python port (HaplyHAPI 1.0.1) and Java hAPI write it. Every packet
/// is a type byte, then the device id, then bytes, then IEEE-754 single floats, least significant byte first:
///   reset      host -> board  [0][id]                                     (no answer)
///   set-up     host -> board  [1][id][motor ports][motor directions...][encoder ports][encoder
///                             directions...][0 sensors][0 PWM pins][offset deg, resolution counts/turn per
///                             encoder, in port order]                    (no answer)
///   torques    host -> board  [2][id][tau of each motor port, in port order, N*m]
///   angles     board -> host  [id][angle of each encoder port, in port order, degrees]
/// "ports" bytes: bit k set when port k + 1 is used. The protocol has no version query: the version is told
/// by the answers' shape (a board that answers the set-up, or answers torques with anything but one
/// 1 + 4 n byte frame led by the id, runs another firmware).
/// What the V0.3 firmware does and the driver therefore respects:
/// - It clamps each motor on its own at MAX_TORQUE = 0.123 N*m (which would turn the force): the driver
///   scales both torques together to that limit before it sends, so the board applies what was computed.
/// - A set-up writes each encoder's count as its offset wherever the handle is, and the counts survive a
///   reset and a reconnect: Open() first sends zero torque, and a 9-byte answer led by the id means the
///   board is set up, so it is left as it is. Only a board that answers 1 byte (just powered, or reset) is
///   set up; with HaplySetup::kAskToPark the first such Open() fails (kNotSetUp) asking for the handle to be
///   parked at rest, and the next one sets it up.
/// - It answers whole encoder counts (360 / (resolution / 2) = 0.1475 deg for 4880 counts per turn).
/// - It holds the last torque for ever (no watchdog; a reset does not zero it): every fault, Close() and a
///   SIGINT / SIGTERM (exit_guard.h) end in zero torque written.
/// - Id 0 owns every unused pin and sensor: a board asked with id 0 answers 29 bytes; refused.
/// Threads: an I/O thread of its own sends one torque packet per period (absolute deadlines on
/// CLOCK_MONOTONIC) and reads the answers as a stream: an answer that comes a tick or more late (USB latency)
/// is used when it comes, up to answer_timeout after its packet; the servo thread reads states and writes
/// forces through lock-free triple buffers, or runs inside the I/O thread right after the angles arrive
/// (SetFrameHook). Safety of its own: a non-finite torque is never sent, and after any fault (unplugged:
/// EIO or EOF; garbage frames in a row; no answer; another firmware) the device sends zero torque when the
/// port still takes it, stops, and reports the fault.

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "kinhaptics/haptics/device.h"
#include "kinhaptics/haptics/frame_link.h"
#include "kinhaptics/haptics/haply_pantograph.h"
#include "kinhaptics/haptics/timing_stats.h"

namespace kinhaptics::haptics {

/// hAPI direction codes.
inline constexpr std::uint8_t kHaplyCw = 0;
inline constexpr std::uint8_t kHaplyCcw = 1;
/// The V0.3 firmware's torque limit per motor (MAX_TORQUE in Haply_M0_Firmware_V0_3.h) [N*m].
inline constexpr double kHaplyMaxTorqueV03 = 0.123;

/// What Open() does with a board that has not been set up since it was powered (or was reset).
enum class HaplySetup : std::uint8_t {
  kAskToPark,     ///< the first such Open() fails with kNotSetUp and asks for the handle at rest; the next sets up
  kHandleParked,  ///< set it up at once: the caller knows the handle is parked at rest
};

struct HaplyParams {
  std::string port;             ///< serial device path, e.g. /dev/ttyACM0
  std::uint8_t device_id = 5;   ///< the id the board answers with (the hAPI Python example's 5)
  PantographGeometry geometry;  ///< hardware version 3
  PantographBox box;            ///< usable handle box in P [m]
  /// Board port (1 or 2) of motor and encoder i (i = 0: theta1, i = 1: theta2). Version 3 wires motor 1 to
  /// port 2 and motor 2 to port 1 (HaplyHAPI 1.0.1's example).
  int port_of[2] = {2, 1};
  double encoder_offset_deg[2] = {168.0, 12.0};     ///< angle at power-up (the rest stops) [deg]
  double encoder_resolution[2] = {4880.0, 4880.0};  ///< counts per turn [-]
  std::uint8_t encoder_direction[2] = {kHaplyCcw, kHaplyCcw};
  std::uint8_t motor_direction[2] = {kHaplyCcw, kHaplyCcw};
  /// Per motor: the firmware's MAX_TORQUE clamp, which the driver applies first (both motors scaled together)
  /// [N*m]. More than the firmware's own limit is never sent.
  double torque_peak = kHaplyMaxTorqueV03;
  /// Per motor, indefinitely: the firmware holds any torque up to MAX_TORQUE with no time limit; the motors'
  /// thermal rating is not published (assumed not lower) [N*m].
  double torque_continuous = kHaplyMaxTorqueV03;
  HaplySetup setup = HaplySetup::kAskToPark;
  double max_stiffness = 500.0;  ///< stable rendering stiffness at 1 kHz: assumed (no published figure) [N/m]
  double rate_hz = 1000.0;       ///< exchanges per second [Hz]
  /// An answer is used up to this long after its packet (USB latency); more packets than this covers are never
  /// outstanding [s]. After a bad answer the line is drained until quiet for half of it.
  double answer_timeout = 0.008;
  double answer_wait_fraction = 0.75;  ///< within a tick, wait for an answer up to this part of the period [-]
  /// No good answer for this long: the board stalled [s]. Longer than a busy desktop's scheduling gaps (a GUI
  /// rendering in software on two shared cores starved the I/O thread for over 50 ms).
  double stall_timeout = 0.2;
  int max_bad_frames = 8;            ///< garbage frames in a row before the link counts as broken [-]
  double setup_listen = 0.02;        ///< after the set-up, bytes arriving within this tell another firmware [s]
  double velocity_cutoff_hz = 40.0;  ///< low-pass cutoff of the finite-difference velocity [Hz]
  bool measure_cpu_time = false;     ///< also keep each exchange's thread CPU time (exchange_cpu(); benches)
  int stale_reads = 200;             ///< servo Read() calls without a new frame before kStalled [-]
};

/// The datasheet of a Haply with these parameters (what info() says once open): name, force envelope (the
/// motors' continuous and peak torques through J over the box: PantographForceLimit), stiffness, box in D.
DeviceInfo HaplyNominalInfo(const HaplyParams& p);

/// An angle frame's length for the 2DIY's two encoders: the id, then a float per encoder [bytes].
inline constexpr std::size_t kHaplyAnswerBytes = 1 + 4 * 2;
/// Each of port_of names port 1 or 2, and not the same one.
bool HaplyPortsValid(const HaplyParams& p);
/// Encodes packets into out (capacity cap bytes); returns the length, 0 when it does not fit.
std::size_t EncodeHaplyReset(std::uint8_t id, std::uint8_t* out, std::size_t cap);
std::size_t EncodeHaplySetup(const HaplyParams& p, std::uint8_t* out, std::size_t cap);
/// tau: torques of motors (theta1, theta2) [N*m], written in port order.
std::size_t EncodeHaplyTorques(const HaplyParams& p, const Eigen::Vector2d& tau, std::uint8_t* out, std::size_t cap);
/// Decodes an angle frame of exactly 9 bytes led by p.device_id into joint angles (theta1, theta2) [rad];
/// false for another length, another id, or an angle that is not finite or beyond +-3600 deg.
bool DecodeHaplyAngles(const HaplyParams& p, const std::uint8_t* in, std::size_t n, Eigen::Vector2d* q);
/// Little-endian IEEE-754 single.
void PutHaplyFloat(float v, std::uint8_t* out);
float GetHaplyFloat(const std::uint8_t* in);

/// A serial port that may be the board.
struct SerialPortCandidate {
  std::string path;          ///< /dev/ttyACM0
  std::string usb_id;        ///< "2341:804d", empty when sysfs says nothing
  bool known_board = false;  ///< the USB id is one of kHaplyUsbIds
};
/// USB VID:PID of boards the 2DIY ships with, as far as known (assumed: Arduino Zero and Due native USB,
/// the SAMD21 and SAM3X parts of the Haply M0 and M3 boards; not checked against a real board).
inline constexpr const char* kHaplyUsbIds[] = {"2341:804d", "2341:004d", "2341:003e", "2341:003d", "03eb:2404"};
/// The tty devices under sysfs_tty (default /sys/class/tty) whose USB id is known; when sysfs names no USB
/// id at all, every ttyACM* under dev (default /dev). Sorted by path. Allocates; not a servo-thread call.
std::vector<SerialPortCandidate> FindHaplyPorts(const std::string& sysfs_tty = "/sys/class/tty",
                                                const std::string& dev = "/dev");

class HaplyDevice final : public FrameLinkedDevice {
 public:
  explicit HaplyDevice(const HaplyParams& params);
  ~HaplyDevice() override;
  HaplyDevice(const HaplyDevice&) = delete;
  HaplyDevice& operator=(const HaplyDevice&) = delete;

  /// Opens the port (termios raw, 8N1, no flow control), probes the board with zero torque, sets it up only
  /// when it is not (see HaplySetup), checks that the firmware answers as the supported one, and starts the
  /// I/O thread; false with error() and message() set.
  bool Open() override;
  /// Zero torque, stops the I/O thread, closes the port; the board stays set up. Safe to call twice.
  void Close() override;
  /// A kind of its own; the servo loop runs it in its force-device slot (the stylus's): see the README.
  DeviceKind kind() const override { return DeviceKind::kHaply; }
  /// Valid after Open(): name, force envelope (motor torques through J over the box), box in D.
  const DeviceInfo& info() const override { return info_; }
  /// Newest handle state in D; buttons bit 0 always set (the 2DIY has no button: held whenever connected).
  bool Read(DeviceState* state) override;

  /// The open/fault reason in words (port path, errno text, byte counts); not a servo-thread call.
  std::string message() const;
  /// True while the port is open.
  bool port_open() const { return fd_.load(std::memory_order_acquire) >= 0; }
  /// Exchanges done (ticks), states published from a fresh answer, and answers that were garbage or missing
  /// (ticks without a fresh answer) (I/O thread counters).
  std::uint64_t frames() const { return frames_.load(std::memory_order_acquire); }
  std::uint64_t good_frames() const { return good_total_.load(std::memory_order_acquire); }
  /// Zero torque now and from here on, the I/O thread stopped (the process is about to end): for the exit
  /// guard, from any thread; the device reports kNotOpen afterwards.
  void StopForExit();
  std::uint64_t bad_frames() const { return bad_frames_total_.load(std::memory_order_acquire); }
  std::uint64_t missed_answers() const { return missed_total_.load(std::memory_order_acquire); }
  /// The time the I/O thread waits for an answer within a tick, per exchange (0 when one was already there)
  /// [s]: the I/O thread adds to the histogram; read it after Close() (or while stopped).
  const DurationHistogram& answer_wait() const;
  /// Compute time of the I/O thread per exchange, excluding the wait for the answer and any resync_wait [s]
  /// (same rule).
  const DurationHistogram& exchange_compute() const;
  /// Of exchange_compute: the serial syscalls outside the answer wait (the reads, the queue check when one is
  /// due, the torque packet's write): the kernel's part [s] (same rule).
  const DurationHistogram& exchange_syscalls() const;
  /// Of exchange_compute: the frame hook (the servo tick run inside the exchange) [s] (same rule).
  const DurationHistogram& exchange_hook() const;
  /// exchange_compute less the syscalls and the hook: the driver's own work (torques, encoding, decoding,
  /// the pantograph's kinematics, the velocity filter, bookkeeping) [s] (same rule).
  const DurationHistogram& exchange_own() const;
  /// After an exchange without a good answer, the next one first listens until the line has been quiet for
  /// half an answer time-out (a late answer would shift every frame after it): that wait on the board, once
  /// per such exchange [s], outside exchange_compute (same rule).
  const DurationHistogram& resync_wait() const;
  /// The I/O thread's CPU time per exchange (CLOCK_THREAD_CPUTIME_ID; the wait blocks and costs next to
  /// none) [s], when measure_cpu_time is set (same rule).
  const DurationHistogram& exchange_cpu() const;
  const HaplyParams& params() const { return params_; }

 private:
  void IoMain();
  void Resync();  // drains the input until it has been quiet for half an answer time-out
  struct Got {
    int frames = 0;          // complete, well-formed frames taken
    bool bad = false;        // the stream held bytes that are not frames (or an answer nobody asked for)
    int err = 0;             // the port failed: errno, -1 for end of file
    std::size_t bytes = 0;   // of the bad stream: its length
    std::uint8_t first = 0;  // and its first byte
  };
  // Reads what the port holds (no wait) and takes the complete frames out of rx_ into the backlog.
  void Collect(Got* g, std::uint64_t* syscall_ns);
  bool NextAnswer(Eigen::Vector2d* q);  // the oldest answer of the backlog
  // Open()'s probe: writes zero torque and collects the answer (until 9 bytes or a quiet gap).
  std::size_t Probe(std::uint8_t* out, std::size_t cap, int* err);
  bool SetUpBoard();  // reset + set-up, listening for another firmware's answer; false with the fault set
  void Fail(DeviceError e, const char* what, int err);
  void SendZeroBestEffort();
  Eigen::Vector2d TorquesFor(const Eigen::Vector3d& f_D) const;
  bool WriteAll(const std::uint8_t* buf, std::size_t n, double timeout_s);
  bool Publish(const Eigen::Vector2d& q, std::uint64_t t_ns, std::uint64_t* hook_ns);  // false: links cannot take q

  HaplyParams params_;
  mechanisms::FiveBar fb_;
  DeviceInfo info_;
  std::atomic<int> fd_{-1};
  char message_[384] = "not open";
  std::atomic<bool> stop_{false};
  std::thread io_;
  std::atomic<std::uint64_t> frames_{0};
  std::atomic<std::uint64_t> bad_frames_total_{0};
  std::atomic<std::uint64_t> missed_total_{0};
  std::atomic<std::uint64_t> good_total_{0};
  std::atomic<bool> io_done_{true};  // the I/O thread has stopped writing
  bool park_asked_ = false;          // kAskToPark: the request was made; the next Open() sets up
  std::unique_ptr<DurationHistogram> wait_hist_;
  std::unique_ptr<DurationHistogram> compute_hist_;
  std::unique_ptr<DurationHistogram> cpu_hist_;
  std::unique_ptr<DurationHistogram> syscall_hist_;
  std::unique_ptr<DurationHistogram> hook_hist_;
  std::unique_ptr<DurationHistogram> own_hist_;
  std::unique_ptr<DurationHistogram> resync_hist_;
  // I/O-thread state.
  PantographPose pose_;
  bool have_pose_ = false;
  bool have_prev_ = false;
  std::uint64_t t_prev_ns_ = 0;
  Eigen::Vector2d p_prev_D_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d v_filtered_D_ = Eigen::Vector2d::Zero();
  std::size_t rx_len_ = 0;            // bytes of rx_ not yet taken (a partial frame)
  int in_flight_ = 0;                 // packets written whose answer has not come
  static constexpr int kBacklog = 3;  // answers kept for the ticks to come (the newest)
  Eigen::Vector2d backlog_[kBacklog];
  int backlog_head_ = 0, backlog_n_ = 0;
  std::uint8_t rx_[512] = {};
  bool hook_force_ = false;  // the last frame's hook wrote the force for the next exchange
  // Servo-thread state.
  int reads_without_frame_ = 0;
};

}  // namespace kinhaptics::haptics
