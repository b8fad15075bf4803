#include "kinhaptics/haptics/haply_device.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <numbers>
#include <thread>

#include "clock.h"
#include "kinhaptics/haptics/exit_guard.h"

namespace kinhaptics::haptics {
namespace {

// Open(): the first answer may take this long [s]. Not in the servo loop: generous, since a desktop loaded by
// software rendering and parallel builds starved the stand-in board's thread for over 50 ms in the GUI tests.
constexpr double kProbeTimeout = 0.25;

// Guards HaplyDevice::message_ (written by Open() and by the I/O thread's single fault, read by the GUI).
std::mutex& MessageMutex() {
  static std::mutex m;
  return m;
}

using internal::NowNs;
using internal::ThreadCpuNs;
using internal::ToTimespec;

}  // namespace

HaplyDevice::HaplyDevice(const HaplyParams& params)
    : params_(params),
      fb_(PantographAsFiveBar(params.geometry)),
      wait_hist_(std::make_unique<DurationHistogram>()),
      compute_hist_(std::make_unique<DurationHistogram>()),
      cpu_hist_(std::make_unique<DurationHistogram>()),
      syscall_hist_(std::make_unique<DurationHistogram>()),
      hook_hist_(std::make_unique<DurationHistogram>()),
      own_hist_(std::make_unique<DurationHistogram>()),
      resync_hist_(std::make_unique<DurationHistogram>()) {
  std::snprintf(info_.name, sizeof(info_.name), "Haply 2DIY (not open)");
  info_.renders_force = true;
}

HaplyDevice::~HaplyDevice() { Close(); }

std::string HaplyDevice::message() const {
  std::lock_guard<std::mutex> lock(MessageMutex());
  return message_;
}

const DurationHistogram& HaplyDevice::answer_wait() const { return *wait_hist_; }
const DurationHistogram& HaplyDevice::exchange_compute() const { return *compute_hist_; }
const DurationHistogram& HaplyDevice::exchange_cpu() const { return *cpu_hist_; }
const DurationHistogram& HaplyDevice::exchange_syscalls() const { return *syscall_hist_; }
const DurationHistogram& HaplyDevice::exchange_hook() const { return *hook_hist_; }
const DurationHistogram& HaplyDevice::exchange_own() const { return *own_hist_; }
const DurationHistogram& HaplyDevice::resync_wait() const { return *resync_hist_; }

void HaplyDevice::Fail(DeviceError e, const char* what, int err) {
  {
    std::lock_guard<std::mutex> lock(MessageMutex());
    if (err != 0) {
      std::snprintf(message_, sizeof(message_), "%s: %s (%s)", params_.port.c_str(), what, std::strerror(err));
    } else {
      std::snprintf(message_, sizeof(message_), "%s: %s", params_.port.c_str(), what);
    }
  }
  error_.store(e, std::memory_order_release);
}

bool HaplyDevice::WriteAll(const std::uint8_t* buf, std::size_t n, double timeout_s) {
  const int fd = fd_.load(std::memory_order_acquire);
  std::uint64_t until = NowNs() + static_cast<std::uint64_t>(timeout_s * 1e9);
  bool extended = false;
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(fd, buf + done, n - done);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno == EINTR) continue;
    if (w < 0 && errno != EAGAIN) return false;
    const std::uint64_t now = NowNs();
    // Half a packet on the wire would shift every packet after it: once begun, a packet gets the stall
    // time-out to finish, and one that cannot finish is reported as EPROTO (the link is lost).
    if (done > 0 && !extended) {
      until = std::max(until, now + static_cast<std::uint64_t>(params_.stall_timeout * 1e9));
      extended = true;
    }
    if (now >= until) {
      errno = done == 0 ? EAGAIN : EPROTO;
      return false;
    }
    pollfd p{fd, POLLOUT, 0};
    const timespec ts = ToTimespec(until - now);
    ppoll(&p, 1, &ts, nullptr);
  }
  return true;
}

void HaplyDevice::SendZeroBestEffort() {
  if (fd_.load(std::memory_order_acquire) < 0) return;
  std::uint8_t buf[16];
  const std::size_t n = EncodeHaplyTorques(params_, Eigen::Vector2d::Zero(), buf, sizeof buf);
  WriteAll(buf, n, 0.002);
}

bool HaplyDevice::NextAnswer(Eigen::Vector2d* q) {
  if (backlog_n_ == 0) return false;
  *q = backlog_[backlog_head_];
  backlog_head_ = (backlog_head_ + 1) % kBacklog;
  --backlog_n_;
  return true;
}

void HaplyDevice::Collect(Got* g, std::uint64_t* syscall_ns) {
  const int fd = fd_.load(std::memory_order_acquire);
  for (;;) {
    if (rx_len_ == sizeof rx_) {  // cannot happen with frames taken as they come: bytes that are not frames
      g->bad = true;
      g->bytes = rx_len_;
      g->first = rx_[0];
      rx_len_ = 0;
    }
    const std::uint64_t t = NowNs();
    const ssize_t r = ::read(fd, rx_ + rx_len_, sizeof rx_ - rx_len_);
    *syscall_ns += NowNs() - t;
    if (r == 0) {
      g->err = -1;
      return;
    }
    if (r < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN) g->err = errno;
      return;
    }
    rx_len_ += static_cast<std::size_t>(r);
    // Every complete frame, in order. A lead byte that is not the id, or angles that do not decode: the stream
    // is out of step. A well-formed frame after the count of packets in flight was given up (a resync while
    // the board was held up) is a late answer, used like the others.
    std::size_t k = 0;
    while (!g->bad && rx_len_ - k >= kHaplyAnswerBytes) {
      Eigen::Vector2d got;
      if (!DecodeHaplyAngles(params_, rx_ + k, kHaplyAnswerBytes, &got)) {
        g->bad = true;
        break;
      }
      // Answers wait their turn (one per tick, as the hAPI reads them): a burst after a delay on the way is
      // spread over the ticks after it; only the newest few are kept, so that none is used very late.
      if (backlog_n_ == kBacklog) {
        backlog_head_ = (backlog_head_ + 1) % kBacklog;
        --backlog_n_;
      }
      backlog_[(backlog_head_ + backlog_n_) % kBacklog] = got;
      ++backlog_n_;
      ++g->frames;
      if (in_flight_ > 0) --in_flight_;
      k += kHaplyAnswerBytes;
    }
    if (!g->bad && rx_len_ > k && rx_[k] != params_.device_id) g->bad = true;  // not even a frame's start
    if (g->bad) {
      backlog_n_ = 0;
      g->bytes = rx_len_ - k;
      g->first = rx_[k];
      rx_len_ = 0;
      return;
    }
    std::memmove(rx_, rx_ + k, rx_len_ - k);
    rx_len_ -= k;
  }
}

Eigen::Vector2d HaplyDevice::TorquesFor(const Eigen::Vector3d& f_D) const {
  if (error() != DeviceError::kNone || exit_stop_.load(std::memory_order_acquire) || !have_pose_ || pose_.singular ||
      !f_D.allFinite()) {
    return Eigen::Vector2d::Zero();
  }
  Eigen::Vector2d tau = TorquesForForce(pose_, DeviceToPantograph(f_D.head<2>()));
  if (!tau.allFinite()) return Eigen::Vector2d::Zero();
  // The firmware clamps each motor on its own at MAX_TORQUE, which turns the force; one scale for both
  // motors here keeps its direction, and the board then applies what was computed. A hair under the limit:
  // the single float sent must not round above it.
  const double limit = std::min(params_.torque_peak, kHaplyMaxTorqueV03) * (1.0 - 1e-6);
  const double worst = tau.cwiseAbs().maxCoeff();
  if (worst > limit) tau *= limit / worst;
  return tau;
}

bool HaplyDevice::Publish(const Eigen::Vector2d& q, std::uint64_t t_ns, std::uint64_t* hook_ns) {
  const auto pose = SolvePantograph(fb_, q);
  if (!pose) return false;  // angles the links cannot take: garbage
  pose_ = *pose;
  have_pose_ = true;
  const Eigen::Vector2d p_D = PantographToDevice(pose_.p_PE);
  if (have_prev_ && t_ns > t_prev_ns_) {
    // Finite differences of the fitted position through a first-order low-pass: alpha = 1 - exp(-2 pi fc dt).
    const double dt = static_cast<double>(t_ns - t_prev_ns_) * 1e-9;
    const double alpha = 1.0 - std::exp(-2.0 * std::numbers::pi * params_.velocity_cutoff_hz * dt);
    v_filtered_D_ += alpha * ((p_D - p_prev_D_) / dt - v_filtered_D_);
  }
  p_prev_D_ = p_D;
  t_prev_ns_ = t_ns;
  have_prev_ = true;
  DeviceState st;
  st.p_D = {p_D.x(), p_D.y(), 0.0};
  st.v_D = {v_filtered_D_.x(), v_filtered_D_.y(), 0.0};
  st.buttons = 1;  // no button on the 2DIY: the handle is held whenever the board is connected
  // Published always: a loop on its own clock reads it even while another loop's hook is installed (the
  // hooked loop then ticks on the mouse and the next torques come from the force buffer).
  link_.Publish(st);
  const std::uint64_t t_hook = NowNs();
  hook_force_ = link_.RunHook(st);
  *hook_ns = NowNs() - t_hook;
  return true;
}

void HaplyDevice::Resync() {
  const int fd = fd_.load(std::memory_order_acquire);
  const std::uint64_t quiet = static_cast<std::uint64_t>(0.5 * params_.answer_timeout * 1e9);
  const std::uint64_t give_up = NowNs() + 4 * quiet;
  std::uint64_t last_byte = NowNs();
  for (std::uint64_t now = last_byte; now < give_up && now - last_byte < quiet; now = NowNs()) {
    const ssize_t r = ::read(fd, rx_, sizeof rx_);
    if (r > 0) {
      last_byte = NowNs();
      continue;
    }
    if (r == 0 || (errno != EAGAIN && errno != EINTR)) return;  // the exchange after it reports the port
    pollfd p{fd, POLLIN, 0};
    const timespec ts = ToTimespec(quiet - (now - last_byte));
    ppoll(&p, 1, &ts, nullptr);
  }
  rx_len_ = 0;
  in_flight_ = 0;
  backlog_n_ = 0;
}

void HaplyDevice::IoMain() {
  const std::uint64_t period = static_cast<std::uint64_t>(1e9 / params_.rate_hz);
  const int max_in_flight = 1 + static_cast<int>(std::ceil(params_.answer_timeout * params_.rate_hz));
  const std::uint64_t wait_budget =
      static_cast<std::uint64_t>(std::clamp(params_.answer_wait_fraction, 0.0, 0.95) * static_cast<double>(period));
  const int fd = fd_.load(std::memory_order_acquire);
  std::uint64_t next = NowNs();
  std::uint64_t last_good = next;
  std::uint64_t last_answer = next;
  int bad_in_row = 0;
  bool resync = false;
  bool check_queue = false;
  Got fault;  // the last bad stream, for the message
  while (!stop_.load(std::memory_order_acquire)) {
    next += period;
    const std::uint64_t now = NowNs();
    if (next + period < now) next = now;  // late by more than a period: no burst of catch-up exchanges
    const timespec ts = ToTimespec(next);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    if (stop_.load(std::memory_order_acquire)) break;
    if (exit_stop_.load(std::memory_order_acquire)) {
      SendZeroBestEffort();
      break;
    }
    const std::uint64_t t0 = NowNs();
    const std::uint64_t cpu0 = params_.measure_cpu_time ? ThreadCpuNs() : 0;
    link_.TakeForce(hook_force_, &force_cmd_);
    std::uint64_t resync_ns = 0, syscall_ns = 0, hook_ns = 0, wait_ns = 0;
    if (resync) {
      // After a bad answer, let the line go quiet first: a late answer still arriving would otherwise shift
      // every frame after it. A wait on the board, not work: measured on its own.
      const std::uint64_t r0 = NowNs();
      Resync();
      resync_ns = NowNs() - r0;
      resync_hist_->Add(static_cast<double>(resync_ns) * 1e-9);
      resync = false;
    }
    // 1. Answers that came since the last tick (late ones included): the newest is published.
    Got got;
    Eigen::Vector2d q;
    Collect(&got, &syscall_ns);
    bool published = false, undecodable = false;
    if (got.frames > 0) last_answer = NowNs();
    if (!got.bad && got.err == 0 && NextAnswer(&q)) {
      published = Publish(q, NowNs(), &hook_ns);
      undecodable = !published;
    }
    // 2. This tick's torques, unless the board is behind (too many unanswered, or unread by it).
    bool behind = in_flight_ >= max_in_flight;
    if (!behind && check_queue) {
      int queued = 0;
      const std::uint64_t tq = NowNs();
      behind = ioctl(fd, TIOCOUTQ, &queued) == 0 && queued > static_cast<int>(2 * (2 + 8));
      syscall_ns += NowNs() - tq;
    }
    bool write_failed = false;
    int write_err = 0;
    if (!got.bad && got.err == 0 && !undecodable && !behind) {
      std::uint8_t out[16];
      const std::size_t n_out = EncodeHaplyTorques(params_, TorquesFor(force_cmd_), out, sizeof out);
      const std::uint64_t tw = NowNs();
      if (WriteAll(out, n_out, 0.5 * static_cast<double>(period) * 1e-9)) {
        ++in_flight_;
      } else if (errno != EAGAIN) {
        write_failed = true;
        write_err = errno;
      }
      syscall_ns += NowNs() - tw;
    }
    // 3. No answer yet this tick: wait for one for part of the period.
    const std::uint64_t wait_end = t0 + wait_budget;
    while (!published && !undecodable && !got.bad && got.err == 0 && !write_failed && in_flight_ > 0) {
      const std::uint64_t tp = NowNs();
      if (tp >= wait_end) break;
      pollfd pf{fd, POLLIN, 0};
      const timespec left = ToTimespec(wait_end - tp);
      const int pr = ppoll(&pf, 1, &left, nullptr);
      wait_ns += NowNs() - tp;
      if (pr > 0 && (pf.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0 && (pf.revents & POLLIN) == 0) {
        got.err = EIO;
        break;
      }
      if (pr <= 0) continue;
      Collect(&got, &syscall_ns);
      if (got.frames > 0) last_answer = NowNs();
      if (!got.bad && got.err == 0 && NextAnswer(&q)) {
        published = Publish(q, NowNs(), &hook_ns);
        undecodable = !published;
      }
    }
    const std::uint64_t t1 = NowNs();
    const double compute = static_cast<double>(t1 - t0 - resync_ns - wait_ns) * 1e-9;
    wait_hist_->Add(static_cast<double>(wait_ns) * 1e-9);
    compute_hist_->Add(compute);
    syscall_hist_->Add(static_cast<double>(syscall_ns) * 1e-9);
    hook_hist_->Add(static_cast<double>(hook_ns) * 1e-9);
    own_hist_->Add(compute - static_cast<double>(syscall_ns + hook_ns) * 1e-9);
    if (params_.measure_cpu_time) cpu_hist_->Add(static_cast<double>(ThreadCpuNs() - cpu0) * 1e-9);
    frames_.fetch_add(1, std::memory_order_acq_rel);
    if (got.err != 0 || write_failed) {
      const int e = got.err != 0 ? got.err : write_err;
      SendZeroBestEffort();
      if (e == EPROTO) {
        Fail(DeviceError::kStalled, "the board stopped reading in the middle of a torque packet", 0);
      } else {
        Fail(DeviceError::kUnplugged, e == -1 ? "end of file on the port" : "the port failed", e == -1 ? 0 : e);
      }
      break;
    }
    if (published) {
      good_total_.fetch_add(1, std::memory_order_acq_rel);
      bad_in_row = 0;
      last_good = t1;
      check_queue = false;
      continue;
    }
    check_queue = true;
    if (got.bad || undecodable) {
      resync = true;
      if (got.bad) fault = got;
      bad_frames_total_.fetch_add(1, std::memory_order_acq_rel);
      if (++bad_in_row >= params_.max_bad_frames) {
        char what[96];
        std::snprintf(what, sizeof what, "%d answers in a row that do not decode (the last: %zu bytes led by 0x%02x)",
                      bad_in_row, fault.bytes, fault.first);
        SendZeroBestEffort();
        Fail(DeviceError::kGarbage, what, 0);
        break;
      }
    } else {
      missed_total_.fetch_add(1, std::memory_order_acq_rel);  // no fresh answer this tick: not an error
      // Behind, and nothing for longer than an answer may take: the answers were lost; count from zero.
      if (behind && static_cast<double>(t1 - last_answer) * 1e-9 > params_.answer_timeout) resync = true;
    }
    if (static_cast<double>(t1 - last_good) * 1e-9 > params_.stall_timeout) {
      char what[96];
      std::snprintf(what, sizeof what, "no good answer for %.0f ms", static_cast<double>(t1 - last_good) * 1e-6);
      SendZeroBestEffort();
      Fail(DeviceError::kStalled, what, 0);
      break;
    }
  }
  io_done_.store(true, std::memory_order_release);
}

std::size_t HaplyDevice::Probe(std::uint8_t* out, std::size_t cap, int* err) {
  const int fd = fd_.load(std::memory_order_acquire);
  *err = 0;
  std::uint8_t pkt[16];
  const std::size_t n = EncodeHaplyTorques(params_, Eigen::Vector2d::Zero(), pkt, sizeof pkt);
  if (!WriteAll(pkt, n, 0.05)) {
    *err = errno == EAGAIN ? 0 : errno;
    return 0;
  }
  // The answer comes whole: 9 bytes from a set-up board, 1 before a set-up. Listen until 9 bytes, or until
  // a quiet gap after the first byte, or the probe's time-out.
  const std::uint64_t end = NowNs() + static_cast<std::uint64_t>(kProbeTimeout * 1e9);
  const std::uint64_t gap = static_cast<std::uint64_t>(params_.setup_listen * 1e9);
  std::size_t got = 0;
  std::uint64_t last = 0;
  for (std::uint64_t now = NowNs(); now < end && got < cap; now = NowNs()) {
    if (got >= kHaplyAnswerBytes && out[0] == params_.device_id) break;
    std::uint64_t until = end;
    if (got > 0) until = std::min(end, last + gap);
    if (now >= until) break;
    pollfd p{fd, POLLIN, 0};
    const timespec ts = ToTimespec(until - now);
    if (ppoll(&p, 1, &ts, nullptr) <= 0) continue;
    const ssize_t r = ::read(fd, out + got, cap - got);
    if (r > 0) {
      got += static_cast<std::size_t>(r);
      last = NowNs();
    } else if (r == 0 || (errno != EAGAIN && errno != EINTR)) {
      *err = r == 0 ? -1 : errno;
      return got;
    }
  }
  return got;
}

bool HaplyDevice::SetUpBoard() {
  const int fd = fd_.load(std::memory_order_acquire);
  std::uint8_t buf[64];
  std::size_t n = EncodeHaplyReset(params_.device_id, buf, sizeof buf);
  bool ok = WriteAll(buf, n, 0.05);
  n = EncodeHaplySetup(params_, buf, sizeof buf);
  ok = ok && WriteAll(buf, n, 0.05);
  if (!ok) {
    const int e = errno;
    Close();
    Fail(DeviceError::kPortFailed, "cannot write the set-up", e);
    return false;
  }
  // The supported firmware does not answer a reset or a set-up: bytes now mean another firmware.
  const std::uint64_t listen_end = NowNs() + static_cast<std::uint64_t>(params_.setup_listen * 1e9);
  std::size_t answered = 0;
  std::uint8_t first = 0;
  for (std::uint64_t now = NowNs(); now < listen_end; now = NowNs()) {
    pollfd p{fd, POLLIN, 0};
    const timespec ts = ToTimespec(listen_end - now);
    if (ppoll(&p, 1, &ts, nullptr) <= 0) continue;
    const ssize_t r = ::read(fd, buf, sizeof buf);
    if (r > 0) {
      if (answered == 0) first = buf[0];
      answered += static_cast<std::size_t>(r);
    } else if (r == 0 || (errno != EAGAIN && errno != EINTR)) {
      const int e = r == 0 ? 0 : errno;
      Close();
      Fail(DeviceError::kUnplugged, "the port failed during the set-up", e);
      return false;
    }
  }
  if (answered > 0) {
    char what[160];
    std::snprintf(what, sizeof what,
                  "the board answered the set-up with %zu bytes led by 0x%02x; the supported firmware (Haply M0 "
                  "V0.3, hAPI protocol) does not answer it",
                  answered, first);
    SendZeroBestEffort();
    Close();
    Fail(DeviceError::kWrongFirmware, what, 0);
    return false;
  }
  // The board reads the reset and the set-up first.
  const std::uint64_t drain_end = NowNs() + static_cast<std::uint64_t>(kProbeTimeout * 1e9);
  for (int queued = 1; NowNs() < drain_end && ioctl(fd, TIOCOUTQ, &queued) == 0 && queued > 0;) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return true;
}

bool HaplyDevice::Open() {
  if (fd_.load(std::memory_order_acquire) >= 0 && error() == DeviceError::kNone) return true;
  Close();
  if (!HaplyPortsValid(params_)) {
    Fail(DeviceError::kPortFailed, "motor ports must be 1 and 2", 0);
    return false;
  }
  if (params_.device_id == 0) {
    Fail(DeviceError::kPortFailed,
         "device id 0 cannot be used: the V0.3 firmware gives every unused pin and sensor the id 0, so it would "
         "answer 29 bytes (5 sensors and 2 encoders) instead of 9; use 1 to 255",
         0);
    return false;
  }
  const int fd = ::open(params_.port.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    Fail(DeviceError::kPortFailed, "cannot open", errno);
    return false;
  }
  termios tio{};
  if (!isatty(fd) || tcgetattr(fd, &tio) != 0) {
    ::close(fd);
    Fail(DeviceError::kPortFailed, "not a serial port", ENOTTY);
    return false;
  }
  // Raw 8N1, no flow control, reads return what is there. USB CDC ignores the baud; 115200 is nominal.
  cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  cfsetispeed(&tio, B115200);
  cfsetospeed(&tio, B115200);
  if (tcsetattr(fd, TCSANOW, &tio) != 0) {
    const int e = errno;
    ::close(fd);
    Fail(DeviceError::kPortFailed, "cannot set the port raw", e);
    return false;
  }
  tcflush(fd, TCIOFLUSH);
  fd_.store(fd, std::memory_order_release);
  error_.store(DeviceError::kNone, std::memory_order_release);  // so that TorquesFor works
  exit_stop_.store(false, std::memory_order_release);
  have_pose_ = false;
  have_prev_ = false;
  rx_len_ = 0;
  in_flight_ = 0;
  backlog_n_ = 0;
  v_filtered_D_.setZero();

  // Let the line go quiet: answers to an earlier session's last packets may still be on their way.
  {
    const std::uint64_t give_up = NowNs() + static_cast<std::uint64_t>(kProbeTimeout * 1e9);
    const std::uint64_t quiet = static_cast<std::uint64_t>(params_.setup_listen * 1e9);
    std::uint8_t junk[64];
    for (std::uint64_t last = NowNs(), now = last; now < give_up && now - last < quiet; now = NowNs()) {
      pollfd p{fd, POLLIN, 0};
      const timespec ts = ToTimespec(quiet - (now - last));
      if (ppoll(&p, 1, &ts, nullptr) > 0 && ::read(fd, junk, sizeof junk) > 0) last = NowNs();
    }
  }
  // Zero torque first: it stops whatever torque an earlier session left on a set-up board (the firmware
  // holds it), and the answer tells whether the board is set up (9 bytes led by the id: its encoder counts
  // are right and are kept) or not (1 byte).
  std::uint8_t ans[64];
  int err = 0;
  std::size_t got = Probe(ans, sizeof ans, &err);
  bool set_up_now = false;
  if (err == 0 && got == 1 && ans[0] == params_.device_id) {
    if (params_.setup == HaplySetup::kAskToPark && !park_asked_) {
      park_asked_ = true;
      Close();
      Fail(DeviceError::kNotSetUp,
           "park the handle at rest (both links against their stops), then reconnect from the Device panel: the "
           "board was just powered or reset, and its set-up counts the encoders from where the handle is",
           0);
      return false;
    }
    if (!SetUpBoard()) return false;
    set_up_now = true;
    got = Probe(ans, sizeof ans, &err);
  }
  Eigen::Vector2d q;
  std::uint64_t hook_ns = 0;
  if (err != 0 || got != kHaplyAnswerBytes || !DecodeHaplyAngles(params_, ans, got, &q) ||
      !Publish(q, NowNs(), &hook_ns)) {
    char what[192];
    DeviceError e = DeviceError::kWrongFirmware;
    if (err != 0) {
      e = DeviceError::kUnplugged;
      std::snprintf(what, sizeof what, "the port failed at the first exchange");
    } else if (got == 0) {
      e = DeviceError::kStalled;
      std::snprintf(what, sizeof what, "no answer to the first torque packet within %.0f ms", kProbeTimeout * 1e3);
    } else {
      std::snprintf(what, sizeof what,
                    "the first answer was %zu bytes led by 0x%02x, expected %zu led by the id %u (or 1 before a "
                    "set-up): another firmware",
                    got, ans[0], kHaplyAnswerBytes, params_.device_id);
    }
    SendZeroBestEffort();
    Close();
    Fail(e, what, err > 0 ? err : 0);
    return false;
  }
  park_asked_ = false;
  info_ = HaplyNominalInfo(params_);
  {
    std::lock_guard<std::mutex> lock(MessageMutex());
    std::snprintf(message_, sizeof(message_), "%s: open, board id %u, %s", params_.port.c_str(), params_.device_id,
                  set_up_now ? "set up now (the handle at rest)" : "set up before (its encoder counts kept)");
  }
  // Servo side from rest: nothing from a session before.
  link_.Reset();
  last_state_ = DeviceState{};
  last_state_.p_D = {PantographToDevice(pose_.p_PE).x(), PantographToDevice(pose_.p_PE).y(), 0.0};
  last_state_.buttons = 1;
  reads_without_frame_ = 0;
  force_cmd_.setZero();
  hook_force_ = false;
  frames_.store(0, std::memory_order_release);
  good_total_.store(0, std::memory_order_release);
  wait_hist_->Clear();
  compute_hist_->Clear();
  cpu_hist_->Clear();
  syscall_hist_->Clear();
  hook_hist_->Clear();
  own_hist_->Clear();
  resync_hist_->Clear();
  stop_.store(false, std::memory_order_release);
  io_done_.store(false, std::memory_order_release);
  exit_slot_ = RegisterForceStop([](void* self) { static_cast<HaplyDevice*>(self)->StopForExit(); }, this);
  io_ = std::thread([this] { IoMain(); });
  return true;
}

void HaplyDevice::StopForExit() {
  if (fd_.load(std::memory_order_acquire) < 0) return;
  exit_stop_.store(true, std::memory_order_release);
  // The I/O thread sends zero at its next tick and stops. It may be preempted in the middle of a tick with
  // torques computed before the stop (its writes time out within half a period once it runs): wait for it,
  // then zero from here as well, after anything it wrote (the board applies the last packet it reads).
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
  while (!io_done_.load(std::memory_order_acquire) && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  SendZeroBestEffort();
  error_.store(DeviceError::kNotOpen, std::memory_order_release);
}

void HaplyDevice::Close() {
  if (exit_slot_ >= 0) {
    UnregisterForceStop(exit_slot_);
    exit_slot_ = -1;
  }
  link_.DropHook();
  stop_.store(true, std::memory_order_release);
  if (io_.joinable()) io_.join();
  const int fd = fd_.load(std::memory_order_acquire);
  if (fd >= 0) {
    SendZeroBestEffort();
    ::close(fd);
    fd_.store(-1, std::memory_order_release);
  }
  error_.store(DeviceError::kNotOpen, std::memory_order_release);
}

bool HaplyDevice::Read(DeviceState* state) {
  if (error() != DeviceError::kNone) return false;
  if (link_.ReadInFrame(state)) return true;
  DeviceState fresh;
  if (link_.ReadNewest(&fresh)) {
    last_state_ = fresh;
    reads_without_frame_ = 0;
  } else if (++reads_without_frame_ > params_.stale_reads) {
    error_.store(DeviceError::kStalled, std::memory_order_release);  // no message: this is the servo thread
    return false;
  }
  *state = last_state_;
  return true;
}

}  // namespace kinhaptics::haptics
