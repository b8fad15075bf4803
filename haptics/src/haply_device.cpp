#include "kinhaptics/haptics/haply_device.h"

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <numbers>
#include <thread>

#include "clock.h"

namespace kinhaptics::haptics {
namespace {

constexpr std::uint8_t kTypeReset = 0;
constexpr std::uint8_t kTypeSetup = 1;
constexpr std::uint8_t kTypeTorques = 2;
constexpr std::size_t kAnswerBytes = 1 + 4 * 2;  // id + two encoder angles
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kMaxAngleDeg = 3600.0;  // ten turns: beyond it an "angle" is garbage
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

std::uint8_t PortBits(const int port_of[2]) {
  std::uint8_t bits = 0;
  for (int i = 0; i < 2; ++i) bits = static_cast<std::uint8_t>(bits | (1u << (port_of[i] - 1)));
  return bits;
}

// Joint i (0: theta1, 1: theta2) carried at position k of the port-ordered lists.
int JointAtPortSlot(const HaplyParams& p, int k) {
  const int first = std::min(p.port_of[0], p.port_of[1]);
  const int port = k == 0 ? first : std::max(p.port_of[0], p.port_of[1]);
  return p.port_of[0] == port ? 0 : 1;
}

bool ValidPorts(const HaplyParams& p) {
  return (p.port_of[0] == 1 || p.port_of[0] == 2) && (p.port_of[1] == 1 || p.port_of[1] == 2) &&
         p.port_of[0] != p.port_of[1];
}

}  // namespace

void PutHaplyFloat(float v, std::uint8_t* out) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  for (int i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>((bits >> (8 * i)) & 0xffu);
}

float GetHaplyFloat(const std::uint8_t* in) {
  std::uint32_t bits = 0;
  for (int i = 0; i < 4; ++i) bits |= static_cast<std::uint32_t>(in[i]) << (8 * i);
  float v = 0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

std::size_t EncodeHaplyReset(std::uint8_t id, std::uint8_t* out, std::size_t cap) {
  if (cap < 2) return 0;
  out[0] = kTypeReset;
  out[1] = id;
  return 2;
}

std::size_t EncodeHaplySetup(const HaplyParams& p, std::uint8_t* out, std::size_t cap) {
  constexpr std::size_t kLen = 2 + 3 + 3 + 1 + 1 + 16;
  if (cap < kLen || !ValidPorts(p)) return 0;
  std::size_t n = 0;
  out[n++] = kTypeSetup;
  out[n++] = p.device_id;
  out[n++] = PortBits(p.port_of);
  for (int k = 0; k < 2; ++k) out[n++] = p.motor_direction[JointAtPortSlot(p, k)];
  out[n++] = PortBits(p.port_of);
  for (int k = 0; k < 2; ++k) out[n++] = p.encoder_direction[JointAtPortSlot(p, k)];
  out[n++] = 0;  // analog sensors
  out[n++] = 0;  // PWM pins
  for (int k = 0; k < 2; ++k) {
    const int j = JointAtPortSlot(p, k);
    PutHaplyFloat(static_cast<float>(p.encoder_offset_deg[j]), out + n);
    n += 4;
    PutHaplyFloat(static_cast<float>(p.encoder_resolution[j]), out + n);
    n += 4;
  }
  return n;
}

std::size_t EncodeHaplyTorques(const HaplyParams& p, const Eigen::Vector2d& tau, std::uint8_t* out, std::size_t cap) {
  constexpr std::size_t kLen = 2 + 8;
  if (cap < kLen || !ValidPorts(p)) return 0;
  out[0] = kTypeTorques;
  out[1] = p.device_id;
  for (int k = 0; k < 2; ++k) PutHaplyFloat(static_cast<float>(tau[JointAtPortSlot(p, k)]), out + 2 + 4 * k);
  return kLen;
}

bool DecodeHaplyAngles(const HaplyParams& p, const std::uint8_t* in, std::size_t n, Eigen::Vector2d* q) {
  if (n != kAnswerBytes || in[0] != p.device_id || !ValidPorts(p)) return false;
  Eigen::Vector2d out;
  for (int k = 0; k < 2; ++k) {
    const double deg = GetHaplyFloat(in + 1 + 4 * k);
    if (!std::isfinite(deg) || std::abs(deg) > kMaxAngleDeg) return false;
    out[JointAtPortSlot(p, k)] = deg * kDegToRad;
  }
  *q = out;
  return true;
}

std::vector<SerialPortCandidate> FindHaplyPorts(const std::string& sysfs_tty, const std::string& dev) {
  std::vector<SerialPortCandidate> known, acm;
  bool any_usb_id = false;
  auto read_line = [](const std::string& path) {
    std::ifstream f(path);
    std::string s;
    if (f) std::getline(f, s);
    return s;
  };
  if (DIR* d = opendir(sysfs_tty.c_str())) {
    while (const dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (name == "." || name == "..") continue;
      // ttyACM0/device is the USB interface; its parent holds the device's idVendor and idProduct.
      const std::string base = sysfs_tty + "/" + name + "/device/..";
      const std::string vid = read_line(base + "/idVendor"), pid = read_line(base + "/idProduct");
      if (vid.empty() || pid.empty()) continue;
      any_usb_id = true;
      SerialPortCandidate c{dev + "/" + name, vid + ":" + pid, false};
      for (const char* id : kHaplyUsbIds) c.known_board = c.known_board || c.usb_id == id;
      if (c.known_board) known.push_back(c);
    }
    closedir(d);
  }
  if (!any_usb_id) {
    if (DIR* d = opendir(dev.c_str())) {
      while (const dirent* e = readdir(d)) {
        const std::string name = e->d_name;
        if (name.rfind("ttyACM", 0) == 0) acm.push_back({dev + "/" + name, "", false});
      }
      closedir(d);
    }
  }
  std::vector<SerialPortCandidate>& out = any_usb_id ? known : acm;
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.path < b.path; });
  return out;
}

DeviceInfo HaplyNominalInfo(const HaplyParams& p) {
  DeviceInfo info;
  const mechanisms::FiveBar fb = PantographAsFiveBar(p.geometry);
  std::snprintf(info.name, sizeof(info.name), "Haply 2DIY v3 (hAPI serial)");
  info.max_peak_force = PantographForceLimit(fb, p.box, p.torque_peak);
  info.max_continuous_force = PantographForceLimit(fb, p.box, p.torque_continuous);
  info.max_stiffness = p.max_stiffness;
  const Eigen::Vector2d centre_D = PantographToDevice({0.5 * fb.l0, 0.5 * (p.box.y_min + p.box.y_max)});
  info.workspace[0] = 2.0 * p.box.half_width;
  info.workspace[1] = p.box.y_max - p.box.y_min;
  info.workspace[2] = 0.0;
  info.workspace_centre[0] = centre_D.x();
  info.workspace_centre[1] = centre_D.y();
  info.workspace_centre[2] = 0.0;
  info.renders_force = true;
  return info;
}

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

// Writes the torques, then waits up to timeout_s for one answer frame. Bytes left from before (a late or
// doubled answer, noise) make the exchange bad; *wait_s is the time from the written packet to the answer's
// last byte (or to the timeout); *syscall_ns the time in the syscalls before the wait (stale read, queue
// check, write). A good exchange costs four syscalls: read (stale input, EAGAIN), write (the whole packet),
// ppoll (the wait), read (the answer, into rx_, decoded in place).
HaplyDevice::Xchg HaplyDevice::Exchange(const Eigen::Vector2d& tau, double timeout_s, bool check_queue,
                                        Eigen::Vector2d* q, double* wait_s, std::uint64_t* syscall_ns) {
  Xchg x;
  const int fd = fd_.load(std::memory_order_acquire);
  std::uint8_t out[16];
  const std::size_t n_out = EncodeHaplyTorques(params_, tau, out, sizeof out);
  const std::uint64_t t_io = NowNs();
  // Stale input first: anything here was not asked for.
  std::size_t stale = 0;
  for (;;) {
    const ssize_t r = ::read(fd, rx_, sizeof rx_);
    if (r > 0) {
      if (stale == 0) x.first = rx_[0];
      stale += static_cast<std::size_t>(r);
      continue;
    }
    if (r == 0) {
      x.result = 3;
      return x;
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN) break;
    x.result = 3;
    x.err = errno;
    return x;
  }
  // Packets the board has not read yet: more than two means it is behind (torques queued now would act
  // late), and a full queue would cut the next packet in half. This exchange is then missed.
  int queued = 0;
  if (check_queue && ioctl(fd, TIOCOUTQ, &queued) == 0 && queued > static_cast<int>(2 * n_out)) {
    x.result = 2;
    *syscall_ns = NowNs() - t_io;
    return x;
  }
  if (!WriteAll(out, n_out, timeout_s)) {
    if (errno == EAGAIN) {
      x.result = 2;  // the board does not even read
    } else {
      x.result = 3;
      x.err = errno;
    }
    *syscall_ns = NowNs() - t_io;
    return x;
  }
  const std::uint64_t t_sent = NowNs();
  *syscall_ns = t_sent - t_io;
  const std::uint64_t deadline = t_sent + static_cast<std::uint64_t>(timeout_s * 1e9);
  std::size_t got = 0;
  // The answer is never there at once (the board reads the packet first): wait, then read what came.
  for (std::uint64_t now = t_sent;;) {
    pollfd p{fd, POLLIN, 0};
    const timespec ts = ToTimespec(deadline > now ? deadline - now : 0);
    const int pr = ppoll(&p, 1, &ts, nullptr);
    if (pr > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0 && (p.revents & POLLIN) == 0) {
      x.result = 3;
      x.err = EIO;
      return x;
    }
    const ssize_t r = pr > 0 ? ::read(fd, rx_ + got, sizeof rx_ - got) : -1;
    if (r > 0) {
      if (got == 0 && stale == 0) x.first = rx_[0];
      got += static_cast<std::size_t>(r);
      if (got >= kAnswerBytes || got == sizeof rx_) break;
    } else if (r == 0) {
      x.result = 3;
      return x;
    } else if (pr > 0 && errno != EINTR && errno != EAGAIN) {
      x.result = 3;
      x.err = errno;
      return x;
    }
    now = NowNs();
    if (now >= deadline) break;
  }
  *wait_s = static_cast<double>(NowNs() - t_sent) * 1e-9;
  x.bytes = stale + got;
  if (got == 0) {
    x.result = stale > 0 ? 1 : 2;
    return x;
  }
  // Stale bytes, a short answer that never completed, or one that does not decode: bad.
  x.result = stale == 0 && DecodeHaplyAngles(params_, rx_, got, q) ? 0 : 1;
  return x;
}

Eigen::Vector2d HaplyDevice::TorquesFor(const Eigen::Vector3d& f_D) const {
  if (error() != DeviceError::kNone || !have_pose_ || pose_.singular || !f_D.allFinite()) {
    return Eigen::Vector2d::Zero();
  }
  Eigen::Vector2d tau = TorquesForForce(pose_, DeviceToPantograph(f_D.head<2>()));
  if (!tau.allFinite()) return Eigen::Vector2d::Zero();
  // One scale for both motors (the firmware's rule too): the force keeps its direction.
  const double worst = tau.cwiseAbs().maxCoeff();
  if (worst > params_.torque_peak) tau *= params_.torque_peak / worst;
  return tau;
}

bool HaplyDevice::Publish(const Eigen::Vector2d& q, double dt, std::uint64_t* hook_ns) {
  const auto pose = SolvePantograph(fb_, q);
  if (!pose) return false;  // angles the links cannot take: garbage
  pose_ = *pose;
  have_pose_ = true;
  const Eigen::Vector2d p_D = PantographToDevice(pose_.p_PE);
  if (have_prev_ && dt > 0.0) {
    // Finite differences through a first-order low-pass: alpha = 1 - exp(-2 pi fc dt).
    const double alpha = 1.0 - std::exp(-2.0 * std::numbers::pi * params_.velocity_cutoff_hz * dt);
    v_filtered_D_ += alpha * ((p_D - p_prev_D_) / dt - v_filtered_D_);
  }
  p_prev_D_ = p_D;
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
}

void HaplyDevice::IoMain() {
  const std::uint64_t period = static_cast<std::uint64_t>(1e9 / params_.rate_hz);
  const double dt_nominal = 1.0 / params_.rate_hz;
  std::uint64_t next = NowNs();
  std::uint64_t last_good = next;
  int bad_in_row = 0;
  bool resync = false;
  bool check_queue = false;  // Open()'s first exchange was good
  while (!stop_.load(std::memory_order_acquire)) {
    next += period;
    const std::uint64_t now = NowNs();
    if (next + period < now) next = now;  // late by more than a period: no burst of catch-up exchanges
    const timespec ts = ToTimespec(next);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    if (stop_.load(std::memory_order_acquire)) break;
    const std::uint64_t t0 = NowNs();
    const std::uint64_t cpu0 = params_.measure_cpu_time ? ThreadCpuNs() : 0;
    link_.TakeForce(hook_force_, &force_cmd_);
    std::uint64_t resync_ns = 0;
    if (resync) {
      // After a bad or missing answer, let the line go quiet first: a late answer still arriving would
      // otherwise shift every frame after it. A wait on the board, not work: measured on its own.
      const std::uint64_t r0 = NowNs();
      Resync();
      resync_ns = NowNs() - r0;
      resync_hist_->Add(static_cast<double>(resync_ns) * 1e-9);
      resync = false;
    }
    const Eigen::Vector2d tau = TorquesFor(force_cmd_);
    Eigen::Vector2d q;
    double wait = 0;
    std::uint64_t syscall_ns = 0, hook_ns = 0;
    const Xchg x = Exchange(tau, params_.answer_timeout, check_queue, &q, &wait, &syscall_ns);
    bool good = x.result == 0;
    if (good) good = Publish(q, dt_nominal, &hook_ns);
    check_queue = !good;
    const std::uint64_t t1 = NowNs();
    const double compute = static_cast<double>(t1 - t0 - resync_ns) * 1e-9 - wait;
    wait_hist_->Add(wait);
    compute_hist_->Add(compute);
    syscall_hist_->Add(static_cast<double>(syscall_ns) * 1e-9);
    hook_hist_->Add(static_cast<double>(hook_ns) * 1e-9);
    own_hist_->Add(compute - static_cast<double>(syscall_ns + hook_ns) * 1e-9);
    if (params_.measure_cpu_time) cpu_hist_->Add(static_cast<double>(ThreadCpuNs() - cpu0) * 1e-9);
    frames_.fetch_add(1, std::memory_order_acq_rel);
    if (x.result == 3) {
      SendZeroBestEffort();
      if (x.err == EPROTO) {
        Fail(DeviceError::kStalled, "the board stopped reading in the middle of a torque packet", 0);
      } else {
        Fail(DeviceError::kUnplugged, x.err == 0 ? "end of file on the port" : "the port failed", x.err);
      }
      break;
    }
    if (good) {
      bad_in_row = 0;
      last_good = t1;
      continue;
    }
    resync = true;
    if (x.result == 2) {
      missed_total_.fetch_add(1, std::memory_order_acq_rel);
    } else {
      bad_frames_total_.fetch_add(1, std::memory_order_acq_rel);
      if (++bad_in_row >= params_.max_bad_frames) {
        char what[96];
        std::snprintf(what, sizeof what, "%d answers in a row that do not decode (the last: %zu bytes led by 0x%02x)",
                      bad_in_row, x.bytes, x.first);
        SendZeroBestEffort();
        Fail(DeviceError::kGarbage, what, 0);
        break;
      }
    }
    if (static_cast<double>(t1 - last_good) * 1e-9 > params_.stall_timeout) {
      char what[96];
      std::snprintf(what, sizeof what, "no good answer for %.0f ms", static_cast<double>(t1 - last_good) * 1e-6);
      SendZeroBestEffort();
      Fail(DeviceError::kStalled, what, 0);
      break;
    }
  }
}

bool HaplyDevice::Open() {
  if (fd_.load(std::memory_order_acquire) >= 0 && error() == DeviceError::kNone) return true;
  Close();
  if (!ValidPorts(params_)) {
    Fail(DeviceError::kPortFailed, "motor ports must be 1 and 2", 0);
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
  error_.store(DeviceError::kNone, std::memory_order_release);  // so that TorquesFor and Exchange work
  have_pose_ = false;
  have_prev_ = false;
  v_filtered_D_.setZero();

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
  // The board reads the reset and the set-up first (the exchange below refuses to queue behind them).
  const std::uint64_t drain_end = NowNs() + static_cast<std::uint64_t>(kProbeTimeout * 1e9);
  for (int queued = 1; NowNs() < drain_end && ioctl(fd, TIOCOUTQ, &queued) == 0 && queued > 0;) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  // One zero-torque exchange: the answer must be one 9-byte angle frame led by the id.
  Eigen::Vector2d q;
  double wait = 0;
  std::uint64_t syscall_ns = 0, hook_ns = 0;
  const Xchg x = Exchange(Eigen::Vector2d::Zero(), kProbeTimeout, true, &q, &wait, &syscall_ns);
  if (x.result != 0 || !Publish(q, 0.0, &hook_ns)) {
    char what[160];
    DeviceError e = DeviceError::kWrongFirmware;
    if (x.result == 3) {
      e = DeviceError::kUnplugged;
      std::snprintf(what, sizeof what, "the port failed at the first exchange");
    } else if (x.result == 2 && x.bytes == 0) {
      e = DeviceError::kStalled;
      std::snprintf(what, sizeof what, "no answer to the first torque packet within %.0f ms", kProbeTimeout * 1e3);
    } else {
      std::snprintf(what, sizeof what,
                    "the first answer was %zu bytes led by 0x%02x, expected %zu led by the id %u: another firmware",
                    x.bytes, x.first, kAnswerBytes, params_.device_id);
    }
    SendZeroBestEffort();
    Close();
    Fail(e, what, x.result == 3 ? x.err : 0);
    return false;
  }
  info_ = HaplyNominalInfo(params_);
  {
    std::lock_guard<std::mutex> lock(MessageMutex());
    std::snprintf(message_, sizeof(message_), "%s: open, board id %u", params_.port.c_str(), params_.device_id);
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
  wait_hist_->Clear();
  compute_hist_->Clear();
  cpu_hist_->Clear();
  syscall_hist_->Clear();
  hook_hist_->Clear();
  own_hist_->Clear();
  resync_hist_->Clear();
  stop_.store(false, std::memory_order_release);
  io_ = std::thread([this] { IoMain(); });
  return true;
}

void HaplyDevice::Close() {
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

bool HaplyDevice::SetFrameHook(const FrameHook* hook) {
  link_.SetHook(hook);
  return true;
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

bool HaplyDevice::WriteForce(const Eigen::Vector3d& f_D) {
  if (error() != DeviceError::kNone) return false;
  link_.WriteForce(f_D);
  return true;
}

}  // namespace kinhaptics::haptics
