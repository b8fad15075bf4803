// The Haply 2DIY in the GUI: its parameters for a port, the ports that look like the board, and
// the stylus status line. Kept apart from app.cpp so that the device's few lines there stay small.
#include <cstdlib>
#include <string>

#include "app.h"
#include "kinhaptics/haptics/haply_device.h"
#include "kinhaptics/text/number_text.h"

namespace kinhaptics::gui {

haptics::HaplyParams HaplyParamsFor(const std::string& port) {
  haptics::HaplyParams p;
  p.port = port;
  p.stall_timeout = HaplyStallTimeout();
  return p;
}

double HaplyStallTimeout() {
  constexpr double kDefault = haptics::HaplyParams{}.stall_timeout;
  const char* env = std::getenv("KINHAPTICS_HAPLY_STALL_TIMEOUT");
  if (env == nullptr || *env == '\0') return kDefault;
  std::string why;
  const std::optional<double> v = text::ParseNumberText(env, &why);
  // Out of [0.05, 5] s or not a number: the default (a stall must neither trip on jitter nor go unseen).
  return v && *v >= 0.05 && *v <= 5.0 ? *v : kDefault;
}

std::string HaplyPortsText() {
  const auto ports = haptics::FindHaplyPorts();
  if (ports.empty()) return "none found";
  std::string s;
  for (const auto& c : ports) {
    if (!s.empty()) s += ", ";
    s += c.path;
    if (!c.usb_id.empty()) s += " (" + c.usb_id + ")";
  }
  return s;
}

}  // namespace kinhaptics::gui
