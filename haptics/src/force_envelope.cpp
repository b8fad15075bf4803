#include "kinhaptics/haptics/force_envelope.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace kinhaptics::haptics {
namespace {

bool Positive(double v) { return std::isfinite(v) && v > 0.0; }

std::string Field(const char* name, const char* expected, double got) {
  std::ostringstream os;
  os << "force_envelope." << name << " must be " << expected << ", got " << got;
  return os.str();
}

}  // namespace

ForceEnvelope TouchEnvelope() {
  ForceEnvelope e;
  e.continuous_force = 0.88;
  e.peak_force = 3.3;
  e.peak_time = 0.2;
  e.stiffness = 1260.0;
  return e;
}

ForceEnvelope EnvelopeOf(const DeviceInfo& info, double peak_time) {
  ForceEnvelope e;
  if (info.renders_force && Positive(info.max_continuous_force) && Positive(info.max_peak_force)) {
    e.continuous_force = info.max_continuous_force;
    e.peak_force = std::max(info.max_peak_force, info.max_continuous_force);
    e.stiffness = std::isfinite(info.max_stiffness) && info.max_stiffness > 0.0 ? info.max_stiffness : 0.0;
  } else {
    e = TouchEnvelope();
  }
  e.peak_time = std::isfinite(peak_time) && peak_time >= 0.0 ? peak_time : 0.0;
  return e;
}

std::optional<std::string> Validate(const ForceEnvelope& e) {
  if (!Positive(e.continuous_force)) return Field("continuous_force", "> 0 and finite [N]", e.continuous_force);
  if (!std::isfinite(e.peak_force) || e.peak_force < e.continuous_force) {
    return Field("peak_force", ">= continuous_force and finite [N]", e.peak_force);
  }
  if (!std::isfinite(e.peak_time) || e.peak_time < 0.0) return Field("peak_time", ">= 0 and finite [s]", e.peak_time);
  if (!std::isfinite(e.stiffness) || e.stiffness < 0.0) return Field("stiffness", ">= 0 and finite [N/m]", e.stiffness);
  if (!Positive(e.fall_rate)) return Field("fall_rate", "> 0 and finite [N/s]", e.fall_rate);
  return std::nullopt;
}

FrictionFit FitFrictionLaw(double c, const ForceEnvelope& e, double force_scale) {
  const double gain = Positive(force_scale) ? force_scale : 1.0;
  FrictionFit fit;
  fit.c_scene = c;
  fit.c_max = (1.0 - kCouplerReserve) * std::max(0.0, e.continuous_force) / gain;
  fit.c_rendered = std::min(c, fit.c_max);
  fit.fitted = fit.c_rendered < c;
  return fit;
}

std::string Describe(const FrictionFit& fit) {
  char line[200];
  const double continuous = fit.c_max / (1.0 - kCouplerReserve);
  if (fit.fitted) {
    std::snprintf(line, sizeof(line),
                  "c = %.3g N fitted to %.3g N (%.0f %% of the %.3g N continuous force; %.0f %% kept for the coupler)",
                  fit.c_scene, fit.c_rendered, 100.0 * (1.0 - kCouplerReserve), continuous, 100.0 * kCouplerReserve);
  } else {
    std::snprintf(line, sizeof(line), "c = %.3g N rendered as set (fits within %.3g N)", fit.c_scene, fit.c_max);
  }
  return line;
}

EnvelopeLimiter::EnvelopeLimiter(const ForceEnvelope& e, double dt) : env_(e), dt_(dt > 0.0 ? dt : 1e-3) { Reset(); }

void EnvelopeLimiter::Reset() {
  over_time_ = 0;
  exhausted_ = false;
  warm_ = paused_ = false;
  limit_ = env_.peak_force;
}

void EnvelopeLimiter::Update(double sent_norm, double command_norm) {
  const double cont = env_.continuous_force;
  if (!std::isfinite(sent_norm)) sent_norm = limit_;
  if (!std::isfinite(command_norm)) command_norm = 0.0;
  if (warm_) {
    // Warm motors: the budget is spent (it refills only with rest after they have cooled), and the limit
    // falls from what was sent to the continuous force and stays there.
    const bool was_exhausted = exhausted_;
    over_time_ = std::max(over_time_, env_.peak_time);
    exhausted_ = true;
    if (!was_exhausted) limit_ = std::min(limit_, std::max(sent_norm, cont));
    limit_ = std::max(cont, limit_ - env_.fall_rate * dt_);
    return;
  }
  if (sent_norm > cont) {
    over_time_ += dt_;
  } else if (command_norm <= cont && !paused_) {
    over_time_ = std::max(0.0, over_time_ - dt_);
  }
  // The fall from the force now sent to the continuous force takes (sent - cont) / fall_rate: it starts
  // that long before the budget is spent.
  const double above = std::max(0.0, std::min(limit_, sent_norm) - cont);
  const bool was_exhausted = exhausted_;
  if (!exhausted_ && over_time_ + above / env_.fall_rate >= env_.peak_time) exhausted_ = true;
  if (exhausted_ && over_time_ <= 0.0) exhausted_ = false;
  if (exhausted_) {
    // The fall starts from what was sent (not from an unused peak), then goes on at fall_rate.
    if (!was_exhausted) limit_ = std::min(limit_, std::max(sent_norm, cont));
    limit_ = std::max(cont, limit_ - env_.fall_rate * dt_);
  } else {
    limit_ = env_.peak_force;
  }
}

}  // namespace kinhaptics::haptics
