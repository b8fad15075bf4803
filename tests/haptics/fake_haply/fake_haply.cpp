#include "fake_haply.h"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <Eigen/LU>
#include <bitset>
#include <cmath>
#include <cstring>
#include <numbers>

namespace kinhaptics::testing {
namespace {

std::uint64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<std::uint64_t>(ts.tv_nsec);
}

void PutFloat(float v, std::uint8_t* out) {
  std::uint32_t b = 0;
  std::memcpy(&b, &v, 4);
  for (int i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(b >> (8 * i));
}

float GetFloat(const std::uint8_t* in) {
  std::uint32_t b = 0;
  for (int i = 0; i < 4; ++i) b |= static_cast<std::uint32_t>(in[i]) << (8 * i);
  float v = 0;
  std::memcpy(&v, &b, 4);
  return v;
}

void WriteAll(int fd, const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w > 0) {
      p += w;
      n -= static_cast<std::size_t>(w);
    } else if (w < 0 && errno == EAGAIN) {
      usleep(50);
    } else if (w < 0 && errno == EINTR) {
      continue;
    } else {
      return;
    }
  }
}

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

}  // namespace

FakeHaplyBoard::FakeHaplyBoard(const FakeHaplyConfig& config) : cfg_(config), p_(config.start_P), v_(0, 0) {
  trace_.reserve(200000);  // the board allocates nothing while it runs (the allocation test counts the process)
}

FakeHaplyBoard::~FakeHaplyBoard() { Stop(); }

bool FakeHaplyBoard::Forward(const Eigen::Vector2d& q, Eigen::Vector2d* p) const {
  // Elbows, then the intersection of the two distal circles on the side away from the motors (y larger
  // than the elbows' chord: the 2DIY's handle is in front of its elbows).
  const Eigen::Vector2d b1 = cfg_.proximal * Eigen::Vector2d(std::cos(q[0]), std::sin(q[0]));
  const Eigen::Vector2d b2 =
      Eigen::Vector2d(cfg_.motor_spacing, 0) + cfg_.proximal * Eigen::Vector2d(std::cos(q[1]), std::sin(q[1]));
  const Eigen::Vector2d h = b2 - b1;
  const double d = h.norm();
  if (!(d > 0) || d > 2 * cfg_.distal) return false;
  const double half = 0.5 * d;
  const double up = std::sqrt(cfg_.distal * cfg_.distal - half * half);
  const Eigen::Vector2d mid = b1 + 0.5 * h;
  const Eigen::Vector2d n(-h.y() / d, h.x() / d);  // left of b1 -> b2
  *p = mid + up * n;
  return true;
}

bool FakeHaplyBoard::Inverse(const Eigen::Vector2d& p, Eigen::Vector2d* q) const {
  const Eigen::Vector2d bases[2] = {{0, 0}, {cfg_.motor_spacing, 0}};
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector2d r = p - bases[i];
    const double D = r.norm();
    const double c = (cfg_.proximal * cfg_.proximal + D * D - cfg_.distal * cfg_.distal) / (2 * cfg_.proximal * D);
    if (!(std::abs(c) <= 1.0)) return false;
    const double phi = std::atan2(r.y(), r.x()), alpha = std::acos(c);
    (*q)[i] = i == 0 ? phi + alpha : phi - alpha;  // elbows outside: motor 1's to the left, motor 2's right
  }
  return true;
}

bool FakeHaplyBoard::JacobianAt(const Eigen::Vector2d& q, Eigen::Matrix2d* J) const {
  constexpr double h = 1e-6;
  for (int i = 0; i < 2; ++i) {
    Eigen::Vector2d qp = q, qm = q, pp, pm;
    qp[i] += h;
    qm[i] -= h;
    if (!Forward(qp, &pp) || !Forward(qm, &pm)) return false;
    J->col(i) = (pp - pm) / (2 * h);
  }
  return true;
}

bool FakeHaplyBoard::Start() {
  if (openpty(&master_, &slave_, nullptr, nullptr, nullptr) != 0) {
    error_ = std::string("openpty: ") + std::strerror(errno);
    return false;
  }
  termios t{};
  tcgetattr(slave_, &t);
  cfmakeraw(&t);
  tcsetattr(slave_, TCSANOW, &t);
  port_ = ttyname(slave_);
  fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
  start_ns_ = NowNs();
  stop_.store(false);
  thread_ = std::thread([this] { Main(); });
  return true;
}

void FakeHaplyBoard::Stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  if (master_ >= 0) ::close(master_);
  if (slave_ >= 0) ::close(slave_);
  master_ = slave_ = -1;
}

void FakeHaplyBoard::SetFault(FakeHaplyFault f) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    obs_.torque_packets_since_fault = 0;
    obs_.tau_since_fault_max.setZero();
    obs_.tau_last_since_fault = Eigen::Vector2d::Constant(-1);
  }
  fault_.store(f);
}

void FakeHaplyBoard::GarbageBurst(int n) { garbage_left_.store(n); }

void FakeHaplyBoard::LateBurst(int n, double seconds) {
  late_s_.store(seconds);
  late_left_.store(n);
}

void FakeHaplyBoard::Freeze(const Eigen::Vector2d& p_P) {
  std::lock_guard<std::mutex> lock(mu_);
  p_ = p_P;
  v_.setZero();
  frozen_ = true;
}

void FakeHaplyBoard::Release() {
  std::lock_guard<std::mutex> lock(mu_);
  frozen_ = false;
}

FakeHaplyObserved FakeHaplyBoard::Observe() const {
  std::lock_guard<std::mutex> lock(mu_);
  return obs_;
}

std::vector<FakeHaplySample> FakeHaplyBoard::Trace() const {
  std::lock_guard<std::mutex> lock(mu_);
  return trace_;
}

double FakeHaplyBoard::Now() const { return static_cast<double>(NowNs() - start_ns_) * 1e-9; }

Eigen::Vector2d FakeHaplyBoard::HandAt(double t_board) const {
  const auto& h = cfg_.hand;
  if (h.empty()) return p_;
  const double t = cfg_.hand_clock_from_setup ? (hand_t0_ < 0 ? -1.0 : t_board - hand_t0_) : t_board;
  if (t <= h.front().t) return h.front().p_P;
  for (std::size_t i = 1; i < h.size(); ++i) {
    if (t <= h[i].t) {
      const double s = (t - h[i - 1].t) / std::max(1e-9, h[i].t - h[i - 1].t);
      return h[i - 1].p_P + s * (h[i].p_P - h[i - 1].p_P);
    }
  }
  return h.back().p_P;
}

// Integrates the handle from t_sim_ to t_now with the torques held (mu_ held).
void FakeHaplyBoard::Step(double t_now) {
  constexpr double kSub = 1e-4;
  while (t_sim_ < t_now) {
    const double dt = std::min(kSub, t_now - t_sim_);
    t_sim_ += dt;
    if (frozen_) continue;
    Eigen::Vector2d f = -cfg_.damping * v_;
    Eigen::Vector2d q;
    Eigen::Matrix2d J;
    if (Inverse(p_, &q) && JacobianAt(q, &J) && std::abs(J.determinant()) > 1e-9) {
      f += J.transpose().inverse() * obs_.tau;  // tau = J^T F
    }
    if (!cfg_.hand.empty()) {
      const Eigen::Vector2d hand = HandAt(t_sim_);
      f += cfg_.hand_stiffness * (hand - p_) - cfg_.hand_damping * v_;
    }
    v_ += dt * f / cfg_.mass;  // semi-implicit Euler
    Eigen::Vector2d p_next = p_ + dt * v_;
    Eigen::Vector2d q_next;
    if (Inverse(p_next, &q_next)) {
      p_ = p_next;
    } else {
      v_.setZero();  // the links' own stop: the handle cannot leave the reachable region
    }
  }
}

std::size_t FakeHaplyBoard::PacketLength(const std::uint8_t* b, std::size_t n) const {
  if (n < 2) return 0;
  switch (b[0]) {
    case 0: return 2;
    case 1: {
      std::size_t k = 2;
      if (n < k + 1) return 0;
      const int motors = static_cast<int>(std::bitset<8>(b[k]).count());
      k += 1 + static_cast<std::size_t>(motors);
      if (n < k + 1) return 0;
      const int encoders = static_cast<int>(std::bitset<8>(b[k]).count());
      k += 1 + static_cast<std::size_t>(encoders);
      if (n < k + 1) return 0;
      k += 1 + b[k];
      if (n < k + 1) return 0;
      k += 1 + b[k];
      k += 8 * static_cast<std::size_t>(encoders);
      return n >= k ? k : 0;
    }
    case 2: {
      const std::size_t k = 2 + 4 * static_cast<std::size_t>(motors_ > 0 ? motors_ : 2);
      return n >= k ? k : 0;
    }
    default: return 1;  // not a packet start: the board drops the byte
  }
}

void FakeHaplyBoard::Handle(const std::uint8_t* b, std::size_t n) {
  std::unique_lock<std::mutex> lock(mu_);
  if (n == 1) {
    if (obs_.protocol_error.empty()) obs_.protocol_error = "unknown packet type " + std::to_string(b[0]);
    return;
  }
  if (b[0] == 0) {
    ++obs_.resets;
    motors_ = 0;
    return;
  }
  if (b[0] == 1) {
    ++obs_.setups;
    if (hand_t0_ < 0) hand_t0_ = Now();
    std::size_t k = 2;
    const std::uint8_t mbits = b[k++];
    motors_ = static_cast<int>(std::bitset<8>(mbits).count());
    k += static_cast<std::size_t>(motors_);
    const std::uint8_t ebits = b[k++];
    const int encoders = static_cast<int>(std::bitset<8>(ebits).count());
    k += static_cast<std::size_t>(encoders);
    k += 1 + b[k];
    k += 1 + b[k];
    bool ok = b[1] == cfg_.device_id && mbits == 0x03 && ebits == 0x03 && encoders == 2;
    // Port order: port 1 first. Joint j sits on port cfg_.port_of[j].
    for (int slot = 0; slot < 2 && ok; ++slot) {
      const int joint = cfg_.port_of[0] == slot + 1 ? 0 : 1;
      const double off = GetFloat(b + k + 8 * static_cast<std::size_t>(slot));
      const double res = GetFloat(b + k + 8 * static_cast<std::size_t>(slot) + 4);
      ok = std::abs(off - cfg_.encoder_offset_deg[joint]) < 1e-3 && std::abs(res - cfg_.encoder_resolution[joint]) < 1e-3;
    }
    obs_.setup_ok = ok;
    if (!ok && obs_.protocol_error.empty()) obs_.protocol_error = "set-up not the expected one";
    if (cfg_.other_firmware) {
      lock.unlock();
      const std::uint8_t answer[5] = {b[1], 0, 0, 0, 0};
      WriteAll(master_, answer, sizeof answer);
    }
    return;
  }
  // Torques, in port order.
  Step(Now());
  Eigen::Vector2d tau;
  for (int slot = 0; slot < 2; ++slot) {
    const int joint = cfg_.port_of[0] == slot + 1 ? 0 : 1;
    tau[joint] = GetFloat(b + 2 + 4 * slot);
  }
  obs_.tau = tau;
  ++obs_.torque_packets;
  if (fault_.load() != FakeHaplyFault::kNone) {
    ++obs_.torque_packets_since_fault;
    obs_.tau_since_fault_max = obs_.tau_since_fault_max.cwiseMax(tau.cwiseAbs());
    obs_.tau_last_since_fault = tau;
  }
  const FakeHaplyFault f = fault_.load();
  if (f == FakeHaplyFault::kStall || f == FakeHaplyFault::kEof) return;
  lock.unlock();
  if (cfg_.answer_delay > 0) usleep(static_cast<useconds_t>(cfg_.answer_delay * 1e6));
  if (late_left_.load() > 0) {
    late_left_.fetch_sub(1);
    usleep(static_cast<useconds_t>(late_s_.load() * 1e6));
  }
  Answer();
}

void FakeHaplyBoard::Answer() {
  std::uint8_t out[9];
  {
    std::lock_guard<std::mutex> lock(mu_);
    Step(Now());
    Eigen::Vector2d q(0, 0);
    Inverse(p_, &q);
    Eigen::Vector2d deg = q * kRadToDeg;
    if (cfg_.quantize) {
      for (int j = 0; j < 2; ++j) {
        const double per_count = 360.0 / (cfg_.encoder_resolution[j] / 2.0);
        deg[j] = std::round(deg[j] / per_count) * per_count;
      }
    }
    out[0] = cfg_.other_firmware ? static_cast<std::uint8_t>('+') : cfg_.device_id;
    for (int slot = 0; slot < 2; ++slot) {
      const int joint = cfg_.port_of[0] == slot + 1 ? 0 : 1;
      PutFloat(static_cast<float>(deg[joint]), out + 1 + 4 * slot);
    }
    obs_.t = t_sim_;
    obs_.p_PE = p_;
    obs_.v_PE = v_;
    obs_.q = q;
    obs_.hand_P = HandAt(t_sim_);
    ++obs_.answers;
    if (trace_.size() < 200000) trace_.push_back({t_sim_, obs_.hand_P, p_, obs_.tau});
  }
  const FakeHaplyFault f = fault_.load();
  if (f == FakeHaplyFault::kGarbage || garbage_left_.load() > 0) {
    if (garbage_left_.load() > 0) garbage_left_.fetch_sub(1);
    for (auto& c : out) {
      rng_ = rng_ * 1664525u + 1013904223u;
      c = static_cast<std::uint8_t>(rng_ >> 24);
    }
    if (out[0] == cfg_.device_id) out[0] ^= 0x80;
    WriteAll(master_, out, sizeof out);
  } else if (f == FakeHaplyFault::kShortReads) {
    // 1, 3, 2 and 3 bytes, 150 us apart: the host's reads return pieces of the frame.
    const std::size_t cuts[5] = {0, 1, 4, 6, 9};
    for (int i = 0; i < 4; ++i) {
      WriteAll(master_, out + cuts[i], cuts[i + 1] - cuts[i]);
      if (i < 3) usleep(150);
    }
  } else {
    WriteAll(master_, out, sizeof out);
  }
}

void FakeHaplyBoard::Main() {
  std::uint8_t buf[512];
  std::size_t have = 0;
  bool ended = false;
  while (!stop_.load()) {
    const FakeHaplyFault f = fault_.load();
    if (f == FakeHaplyFault::kUnplug && master_ >= 0) {
      ::close(slave_);
      ::close(master_);
      master_ = slave_ = -1;
    }
    if (master_ < 0) {
      usleep(1000);
      continue;
    }
    if (f == FakeHaplyFault::kEof && !ended) {
      // A canonical line discipline turns the EOF character into a read of 0 bytes on the host's side.
      termios t{};
      tcgetattr(slave_, &t);
      t.c_lflag |= ICANON;
      t.c_cc[VEOF] = 4;
      tcsetattr(slave_, TCSANOW, &t);
      tcflush(slave_, TCIFLUSH);  // no partial line before it: the EOF character starts the line
      const std::uint8_t eof = 4;
      WriteAll(master_, &eof, 1);
      ended = true;
    }
    pollfd p{master_, POLLIN, 0};
    if (poll(&p, 1, 2) <= 0) continue;
    const ssize_t r = ::read(master_, buf + have, sizeof buf - have);
    if (r <= 0) {
      usleep(200);  // no host on the other side (EIO until it opens the port)
      continue;
    }
    have += static_cast<std::size_t>(r);
    for (;;) {
      const std::size_t len = PacketLength(buf, have);
      if (len == 0) break;
      Handle(buf, len);
      std::memmove(buf, buf + len, have - len);
      have -= len;
    }
    if (have == sizeof buf) have = 0;
  }
}

}  // namespace kinhaptics::testing
