// The board's side of the Haply link that is not the device's thread: the hAPI wire protocol's packets
// (encoded and decoded, as haply_device.h lays them out), the serial ports that may be the board, and the
// datasheet of a 2DIY with given parameters.
#include <dirent.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>

#include "kinhaptics/haptics/haply_device.h"

namespace kinhaptics::haptics {
namespace {

constexpr std::uint8_t kTypeReset = 0;
constexpr std::uint8_t kTypeSetup = 1;
constexpr std::uint8_t kTypeTorques = 2;
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kMaxAngleDeg = 3600.0;  // ten turns: beyond it an "angle" is garbage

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

}  // namespace

bool HaplyPortsValid(const HaplyParams& p) {
  return (p.port_of[0] == 1 || p.port_of[0] == 2) && (p.port_of[1] == 1 || p.port_of[1] == 2) &&
         p.port_of[0] != p.port_of[1];
}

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
  if (cap < kLen || !HaplyPortsValid(p)) return 0;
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
  if (cap < kLen || !HaplyPortsValid(p)) return 0;
  out[0] = kTypeTorques;
  out[1] = p.device_id;
  for (int k = 0; k < 2; ++k) PutHaplyFloat(static_cast<float>(tau[JointAtPortSlot(p, k)]), out + 2 + 4 * k);
  return kLen;
}

bool DecodeHaplyAngles(const HaplyParams& p, const std::uint8_t* in, std::size_t n, Eigen::Vector2d* q) {
  if (n != kHaplyAnswerBytes || in[0] != p.device_id || !HaplyPortsValid(p)) return false;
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
  // The firmware counts at half the encoder's resolution (EncResolution = resolution / 2 in V0.3.0).
  const double counts = 0.5 * std::min(p.encoder_resolution[0], p.encoder_resolution[1]);
  info.position_resolution = counts > 0.0 ? PantographCountStep(fb, p.box, 2.0 * std::numbers::pi / counts) : 0.0;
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

}  // namespace kinhaptics::haptics
