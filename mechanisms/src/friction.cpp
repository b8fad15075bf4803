#include "kinhaptics/mechanisms/friction.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace kinhaptics::mechanisms {

std::optional<FrictionLawFault> CheckFrictionLaw(const FrictionLaw& law) {
  if (!std::isfinite(law.c) || law.c < 0.0) return FrictionLawFault{ParamId::kFrictionC, "must be >= 0 and finite [N]"};
  if (!std::isfinite(law.f1) || !(law.f1 > 0.0 && law.f1 <= 1.0)) {
    return FrictionLawFault{ParamId::kFrictionF1, "must lie in (0, 1]"};
  }
  if (!std::isfinite(law.f2) || !(law.f2 >= 0.0)) return FrictionLawFault{ParamId::kFrictionF2, "must be >= 0"};
  if (!(law.f2 < law.f1)) return FrictionLawFault{ParamId::kFrictionF2, "needs 0 <= f2 < f1 <= 1"};
  return std::nullopt;
}

std::optional<ParamFault> Validate(const FrictionLaw& law) {
  const auto fault = CheckFrictionLaw(law);
  if (!fault) return std::nullopt;
  std::ostringstream os;
  os << fault->rule << ", got ";
  if (fault->factor == ParamId::kFrictionC) {
    os << law.c;
  } else {
    os << "f1 " << law.f1 << " and f2 " << law.f2;
  }
  return ParamFault{fault->factor, -1, os.str()};
}

void ValidateOrThrow(const FrictionLaw& law) {
  if (auto e = Validate(law)) throw std::invalid_argument(ToString(*e));
}

double FrictionMagnitude(const FrictionLaw& law, double d) {
  if (!std::isfinite(d)) return law.c;
  d = std::clamp(d, 0.0, 1.0);
  if (d > law.f1) return 0.0;
  if (d <= law.f2) return law.c;
  return law.c * (law.f1 - d) / (law.f1 - law.f2);
}

std::string_view ToString(RenderingMode m) {
  switch (m) {
    case RenderingMode::kInside:
      return "inside";
    case RenderingMode::kOutside:
      return "outside";
    case RenderingMode::kComposed:
      return "composed";
  }
  return "inside";
}

std::optional<RenderingMode> ParseRenderingMode(std::string_view s) {
  if (s == "inside") return RenderingMode::kInside;
  if (s == "outside") return RenderingMode::kOutside;
  if (s == "composed") return RenderingMode::kComposed;
  return std::nullopt;
}

Definers ComputeDefiners(const SerialArm& arm, const Eigen::Vector2d& q) {
  Definers d;
  d.inside = SingularityIndex(q);
  d.outside = 1.0 - JointLimitIndex(arm, q);
  d.composed = d.inside * d.outside;
  return d;
}

Definers ComputeDefiners(const FiveBar& fb, const FiveBarConfig& c) {
  Definers d;
  d.inside = IndexA(c);
  d.outside = IndexB(c) * (1.0 - JointLimitIndex(fb, c));
  d.composed = d.inside * d.outside;
  return d;
}

}  // namespace kinhaptics::mechanisms
