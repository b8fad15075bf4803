#include "kinhaptics/haptics/device.h"

namespace kinhaptics::haptics {

std::string_view ToString(DeviceKind k) {
  switch (k) {
    case DeviceKind::kMouse:
      return "mouse";
    case DeviceKind::kScripted:
      return "scripted";
    case DeviceKind::kStylus:
      return "stylus";
    case DeviceKind::kHaply:
      return "haply";
  }
  return "unknown";
}

bool ParseDeviceKind(std::string_view s, DeviceKind* k) {
  for (const DeviceKind d : {DeviceKind::kMouse, DeviceKind::kScripted, DeviceKind::kStylus, DeviceKind::kHaply}) {
    if (s == ToString(d)) {
      *k = d;
      return true;
    }
  }
  return false;
}

std::string_view ToString(DeviceError e) {
  switch (e) {
    case DeviceError::kNone:
      return "no error";
    case DeviceError::kNotOpen:
      return "device not open";
    case DeviceError::kLibraryNotFound:
      return "HD library not found";
    case DeviceError::kSymbolMissing:
      return "HD library lacks a required function";
    case DeviceError::kInitFailed:
      return "hdInitDevice failed";
    case DeviceError::kSchedulerFailed:
      return "HD scheduler failed to start";
    case DeviceError::kForceError:
      return "device force error";
    case DeviceError::kCommError:
      return "device communication lost";
    case DeviceError::kOtherError:
      return "device error";
    case DeviceError::kPortFailed:
      return "serial port cannot be opened";
    case DeviceError::kUnplugged:
      return "board unplugged (EIO/EOF on its port)";
    case DeviceError::kGarbage:
      return "board sends garbage";
    case DeviceError::kStalled:
      return "board stopped answering";
    case DeviceError::kWrongFirmware:
      return "board firmware is not the supported hAPI version";
    case DeviceError::kNotSetUp:
      return "board not set up";
  }
  return "unknown";
}

}  // namespace kinhaptics::haptics
