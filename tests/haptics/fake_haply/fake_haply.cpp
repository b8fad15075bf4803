#include "fake_haply.h"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <Eigen/LU>
#include <algorithm>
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
  if (cfg_.set_up_at_start) {
    // As if set up at rest by an earlier session: each port's count written while its shaft stood at the
    // offset angle.
    for (int port = 0; port < 2; ++port) {
      const int j = JointOfPort(port);
      Port& P = ports_[port];
      P.motor_owner = P.encoder_owner = cfg_.device_id;
      P.motor_dir = P.encoder_dir = 1;
      P.has_encoder = true;
      P.res_half = static_cast<float>(cfg_.encoder_resolution[j]) / 2.0f;
      const float off = static_cast<float>(cfg_.encoder_offset_deg[j]);
      const double at_rest = cfg_.encoder_offset_deg[j] * (cfg_.encoder_resolution[j] / 2.0) / 360.0;
      if (cfg_.quantize) {
        P.count_base = static_cast<double>(static_cast<std::int32_t>(off * static_cast<float>(P.res_half) / 360.0f));
        P.shaft_base = std::floor(at_rest);
      } else {
        P.count_base = at_rest;
        P.shaft_base = at_rest;
      }
    }
    obs_.setup_ok = true;
    obs_.owner[0] = obs_.owner[1] = cfg_.device_id;
  }
}

FakeHaplyBoard::~FakeHaplyBoard() { Stop(); }

Eigen::Vector2d FakeHaplyBoard::RestPosition() const {
  Eigen::Vector2d p(0, 0);
  Forward(Eigen::Vector2d(cfg_.encoder_offset_deg[0], cfg_.encoder_offset_deg[1]) / kRadToDeg, &p);
  return p;
}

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

// Integrates the handle from t_sim_ to t_now with the applied torques held (mu_ held).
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
      f += J.transpose().inverse() * obs_.tau_applied;  // tau = J^T F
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

// The shaft's own count of the encoder on `port` (its edges since power-up, in the firmware's half-rate
// counts, positive with the motor angle): whole when quantised (mu_ held).
double FakeHaplyBoard::ShaftCount(int port) const {
  const int j = JointOfPort(port);
  Eigen::Vector2d q(0, 0);
  Inverse(p_, &q);
  const double c = q[j] * kRadToDeg * (cfg_.encoder_resolution[j] / 2.0) / 360.0;
  return cfg_.quantize ? std::floor(c) : c;
}

bool FakeHaplyBoard::Pump(std::uint64_t wait_ns) {
  if (master_ < 0) return false;
  pollfd p{master_, POLLIN, 0};
  const timespec ts{static_cast<time_t>(wait_ns / 1000000000ull), static_cast<long>(wait_ns % 1000000000ull)};
  if (ppoll(&p, 1, &ts, nullptr) <= 0) return true;
  std::uint8_t buf[512];
  const ssize_t r = ::read(master_, buf, std::min(sizeof buf, in_.size() - in_len_));
  if (r == 0) return true;
  if (r < 0) return errno == EAGAIN || errno == EINTR;
  for (ssize_t i = 0; i < r; ++i) in_[(in_head_ + in_len_ + static_cast<std::size_t>(i)) % in_.size()] = buf[i];
  in_len_ += static_cast<std::size_t>(r);
  return true;
}

int FakeHaplyBoard::ReadByte() {
  if (in_len_ == 0) Pump(0);
  if (in_len_ == 0) return 0xff;  // SerialUSB.read() of nothing: -1, a char 0xff on the board's ARM
  const std::uint8_t b = in_[in_head_];
  in_head_ = (in_head_ + 1) % in_.size();
  --in_len_;
  return b;
}

void FakeHaplyBoard::ReadBytes(std::uint8_t* out, std::size_t n) {
  const std::uint64_t until = NowNs() + 1000000000ull;  // Stream::readBytes' default time-out: 1 s
  while (in_len_ < n && NowNs() < until && !stop_.load()) {
    if (!Pump(1000000)) break;
  }
  for (std::size_t i = 0; i < n; ++i) out[i] = in_len_ > 0 ? static_cast<std::uint8_t>(ReadByte()) : 0;
}

void FakeHaplyBoard::DoReset() {
  ReadByte();  // the id: every owner is cleared whatever it is
  for (auto& P : ports_) P.motor_owner = P.encoder_owner = 0;
  for (int& o : pwm_owner_) o = 0;
  for (int& o : sensor_owner_) o = 0;
  std::lock_guard<std::mutex> lock(mu_);
  ++obs_.resets;
  obs_.setup_ok = false;
  obs_.owner[0] = obs_.owner[1] = 0;
}

void FakeHaplyBoard::DoSetup() {
  for (auto& P : ports_) P.motor_owner = P.encoder_owner = 0;
  for (int& o : pwm_owner_) o = 0;
  for (int& o : sensor_owner_) o = 0;
  const int id = ReadByte();
  bool motor_on[2], encoder_on[2];
  int motors = 0, encoders = 0;
  const int mbits = ReadByte();
  for (int i = 0; i < 2; ++i) motors += (motor_on[i] = ((mbits >> i) & 1) != 0) ? 1 : 0;
  for (int i = 0; i < motors; ++i) ports_[i].motor_dir = ReadByte();  // in the order given, not by port
  const int ebits = ReadByte();
  for (int i = 0; i < 2; ++i) encoders += (encoder_on[i] = ((ebits >> i) & 1) != 0) ? 1 : 0;
  for (int i = 0; i < encoders; ++i) ports_[i].encoder_dir = ReadByte();
  const int sensors = ReadByte();
  for (int i = 0; i < sensors; ++i) {
    const int pin = ReadByte() - 40;
    if (pin >= 14 && pin <= 18) sensor_owner_[pin - 14] = id;
  }
  const int pwms = ReadByte();
  for (int i = 0; i < pwms; ++i) {
    const int pin = ReadByte();
    if (pin <= 13) pwm_owner_[pin] = id;
  }
  std::uint8_t params[16] = {};
  if (encoders > 0) ReadBytes(params, 8 * static_cast<std::size_t>(encoders));
  std::unique_lock<std::mutex> lock(mu_);
  bool ok = id == cfg_.device_id && motors == 2 && encoders == 2 && motor_on[0] && motor_on[1];
  for (int port = 0, slot = 0; port < 2; ++port) {
    if (!encoder_on[port]) continue;
    Port& P = ports_[port];
    const float off = GetFloat(params + 8 * slot);
    const float res = GetFloat(params + 8 * slot + 4);
    ++slot;
    P.encoder_owner = id;
    P.has_encoder = true;
    P.res_half = res / 2.0f;
    const double shaft = ShaftCount(port);
    if (cfg_.quantize) {
      P.count_base = static_cast<double>(static_cast<std::int32_t>(off * res / 2.0f / 360.0f));
    } else {
      P.count_base = static_cast<double>(off) * (static_cast<double>(res) / 2.0) / 360.0;
    }
    P.shaft_base = shaft;
    const int j = JointOfPort(port);
    ok = ok && std::abs(off - cfg_.encoder_offset_deg[j]) < 1e-3 && std::abs(res - cfg_.encoder_resolution[j]) < 1e-3;
  }
  for (int port = 0; port < 2; ++port) {
    if (motor_on[port]) ports_[port].motor_owner = id;
  }
  ++obs_.setups;
  if (hand_t0_ < 0) hand_t0_ = Now();
  obs_.setup_ok = ok;
  obs_.owner[0] = static_cast<std::uint8_t>(ports_[0].motor_owner);
  obs_.owner[1] = static_cast<std::uint8_t>(ports_[1].motor_owner);
  if (!ok && obs_.protocol_error.empty()) obs_.protocol_error = "set-up not the expected one";
  lock.unlock();
  if (cfg_.other_firmware) {
    const std::uint8_t answer[5] = {static_cast<std::uint8_t>(id), 0, 0, 0, 0};
    WriteAll(master_, answer, sizeof answer);
  }
}

void FakeHaplyBoard::DoTorques() {
  const int id = ReadByte();
  for (int pin = 0; pin < 14; ++pin) {
    if (pwm_owner_[pin] == id) ReadByte();  // a pulse byte per PWM pin of the id (id 0 owns all 14)
  }
  int motors = 0;
  for (const auto& P : ports_) motors += P.motor_owner == id ? 1 : 0;
  std::uint8_t vals[8] = {};
  ReadBytes(vals, 4 * static_cast<std::size_t>(motors));
  std::unique_lock<std::mutex> lock(mu_);
  if (hand_t0_ < 0) hand_t0_ = Now();
  Step(Now());
  Eigen::Vector2d sent = obs_.tau;
  for (int port = 0, k = 0; port < 2; ++port) {
    Port& P = ports_[port];
    if (P.motor_owner != id) continue;
    const float t = GetFloat(vals + 4 * k++);
    sent[JointOfPort(port)] = t;
    if (!std::isfinite(t)) {
      if (obs_.protocol_error.empty()) obs_.protocol_error = "a torque that is not a number";
      P.duty_torque = 0;
      continue;
    }
    double mag = std::abs(static_cast<double>(t));
    if (mag > kFakeHaplyMaxTorque) {
      mag = kFakeHaplyMaxTorque;  // per motor, on its own: the force's direction turns
      ++obs_.clamped;
    }
    const int duty = static_cast<int>(kFakeHaplyPwmResolution * mag / kFakeHaplyMaxTorque);
    const double applied = duty * kFakeHaplyMaxTorque / kFakeHaplyPwmResolution;
    const double sign = t > 0 ? 1.0 : -1.0;
    P.duty_torque = (P.motor_dir != 0 ? 1.0 : -1.0) * sign * applied;
  }
  obs_.tau = sent;
  for (int port = 0; port < 2; ++port) obs_.tau_applied[JointOfPort(port)] = ports_[port].duty_torque;
  ++obs_.torque_packets;
  const FakeHaplyFault f = fault_.load();
  if (f != FakeHaplyFault::kNone) {
    ++obs_.torque_packets_since_fault;
    obs_.tau_since_fault_max = obs_.tau_since_fault_max.cwiseMax(sent.cwiseAbs());
    obs_.tau_last_since_fault = sent;
  }
  if (f == FakeHaplyFault::kStall || f == FakeHaplyFault::kEof) return;
  lock.unlock();
  if (cfg_.answer_delay > 0) usleep(static_cast<useconds_t>(cfg_.answer_delay * 1e6));
  if (late_left_.load() > 0) {
    late_left_.fetch_sub(1);
    usleep(static_cast<useconds_t>(late_s_.load() * 1e6));
  }
  // The answer: the id, a float per sensor, then per encoder owned by the id.
  std::uint8_t out[32];
  std::size_t n = 0;
  out[n++] = cfg_.other_firmware ? static_cast<std::uint8_t>('+') : static_cast<std::uint8_t>(id);
  lock.lock();
  Step(Now());
  for (int s : sensor_owner_) {
    if (s == id) {
      PutFloat(0.0f, out + n);
      n += 4;
    }
  }
  Eigen::Vector2d q(0, 0);
  Inverse(p_, &q);
  for (int port = 0; port < 2; ++port) {
    const Port& P = ports_[port];
    if (P.encoder_owner != id && !cfg_.other_firmware) continue;
    float deg = 0;
    if (P.has_encoder && P.res_half > 0) {
      const double count = P.count_base + (P.encoder_dir != 0 ? 1.0 : -1.0) * (ShaftCount(port) - P.shaft_base);
      deg = static_cast<float>(360.0 * count / P.res_half);
    }
    PutFloat(deg, out + n);
    n += 4;
  }
  obs_.t = t_sim_;
  obs_.p_PE = p_;
  obs_.v_PE = v_;
  obs_.q = q;
  obs_.hand_P = HandAt(t_sim_);
  ++obs_.answers;
  if (n == 1) ++obs_.short_answers;
  if (trace_.size() < 200000) trace_.push_back({t_sim_, obs_.hand_P, p_, obs_.tau_applied});
  lock.unlock();
  SendAnswer(out, n);
}

void FakeHaplyBoard::SendAnswer(const std::uint8_t* bytes, std::size_t n) {
  std::uint8_t out[32];
  std::memcpy(out, bytes, n);
  const FakeHaplyFault f = fault_.load();
  if (f == FakeHaplyFault::kGarbage || garbage_left_.load() > 0) {
    if (garbage_left_.load() > 0) garbage_left_.fetch_sub(1);
    n = 9;
    for (std::size_t i = 0; i < n; ++i) {
      rng_ = rng_ * 1664525u + 1013904223u;
      out[i] = static_cast<std::uint8_t>(rng_ >> 24);
    }
    if (out[0] == cfg_.device_id) out[0] ^= 0x80;
  } else if (f == FakeHaplyFault::kShortReads && n == 9) {
    // 1, 3, 2 and 3 bytes, 150 us apart: the host's reads return pieces of the frame.
    const std::size_t cuts[5] = {0, 1, 4, 6, 9};
    for (int i = 0; i < 4; ++i) {
      WriteAll(master_, out + cuts[i], cuts[i + 1] - cuts[i]);
      if (i < 3) usleep(150);
    }
    return;
  }
  if (cfg_.latency > 0 && pending_len_ < pending_.size()) {
    Pending& slot = pending_[(pending_head_ + pending_len_) % pending_.size()];
    slot.due_ns = NowNs() + static_cast<std::uint64_t>(cfg_.latency * 1e9);
    std::memcpy(slot.bytes, out, n);
    slot.n = n;
    ++pending_len_;
    return;
  }
  WriteAll(master_, out, n);
}

void FakeHaplyBoard::FlushDue() {
  const std::uint64_t now = NowNs();
  while (pending_len_ > 0 && pending_[pending_head_].due_ns <= now) {
    const Pending& slot = pending_[pending_head_];
    WriteAll(master_, slot.bytes, slot.n);
    pending_head_ = (pending_head_ + 1) % pending_.size();
    --pending_len_;
  }
}

void FakeHaplyBoard::RunCommand() {
  switch (ReadByte()) {
    case 0:
      DoReset();
      break;
    case 1:
      DoSetup();
      break;
    case 2:
      DoTorques();
      break;
    default:
      break;  // not a command: the firmware drops the byte
  }
}

void FakeHaplyBoard::Main() {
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
    if (f == FakeHaplyFault::kEof && !ended_) {
      // A canonical line discipline turns the EOF character into a read of 0 bytes on the host's side.
      termios t{};
      tcgetattr(slave_, &t);
      t.c_lflag |= ICANON;
      t.c_cc[VEOF] = 4;
      tcsetattr(slave_, TCSANOW, &t);
      tcflush(slave_, TCIFLUSH);  // no partial line before it: the EOF character starts the line
      const std::uint8_t eof = 4;
      WriteAll(master_, &eof, 1);
      ended_ = true;
    }
    FlushDue();
    if (in_len_ == 0) {
      // Wait for the host, or until the next answer in the delay line is due.
      std::uint64_t wait_ns = 2000000;
      if (pending_len_ > 0) {
        const std::uint64_t now = NowNs(), due = pending_[pending_head_].due_ns;
        wait_ns = due > now ? std::min(wait_ns, due - now) : 0;
      }
      if (!Pump(wait_ns)) {
        usleep(200);
        continue;
      }
      if (in_len_ == 0) continue;
    }
    RunCommand();
  }
}

}  // namespace kinhaptics::testing
