#pragma once
/// The friction law F(d) of CONVENTIONS.md (paper section 4.2.3) and the force-rendering modes' definers.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace kinhaptics::mechanisms {

/// Friction factors 0 <= f2 < f1 <= 1 and the constant c [N].
struct FrictionLaw {
  double c = 0.6;   ///< friction magnitude at and below f2 [N] (within a Touch's envelope: haptics::FitFrictionLaw)
  double f1 = 0.5;  ///< definer above which there is no friction
  double f2 = 0.1;  ///< definer at and below which the friction is c
};

/// The first rule of the law that `law` breaks, in this order: c >= 0, 0 < f1 <= 1, f2 >= 0, f2 < f1 (all
/// finite). factor is kFrictionC, kFrictionF1 or kFrictionF2; rule says what it must be ("must lie in (0, 1]").
/// The one check of the law: Validate, the scene loader and the GUI all say its fault.
struct FrictionLawFault {
  ParamId factor;
  std::string_view rule;
};
std::optional<FrictionLawFault> CheckFrictionLaw(const FrictionLaw& law);
/// The factor's fault, "RULE, got ..." (the value, or both f1 and f2 for their order), or nullopt.
std::optional<ParamFault> Validate(const FrictionLaw& law);
void ValidateOrThrow(const FrictionLaw& law);

/// F(d) [N]: 0 for f1 < d <= 1; c (f1 - d) / (f1 - f2) for f2 < d <= f1; c for 0 <= d <= f2.
/// d is clamped to [0, 1]; a non-finite d gives c (the safe reading: most friction, bounded).
double FrictionMagnitude(const FrictionLaw& law, double d);

/// Force-rendering modes: inside singularities, the outer working boundary, or both (product).
enum class RenderingMode { kInside, kOutside, kComposed };
std::string_view ToString(RenderingMode m);
std::optional<RenderingMode> ParseRenderingMode(std::string_view s);

/// Definers d in [0, 1] (1 safe, 0 dangerous) of one configuration.
struct Definers {
  double inside = 1;    ///< serial index_j; five-bar index_a
  double outside = 1;   ///< serial 1 - limit index; five-bar index_b (1 - limit index)
  double composed = 1;  ///< inside * outside
  double Get(RenderingMode m) const {
    return m == RenderingMode::kInside ? inside : m == RenderingMode::kOutside ? outside : composed;
  }
};

Definers ComputeDefiners(const SerialArm& arm, const Eigen::Vector2d& q);
Definers ComputeDefiners(const FiveBar& fb, const FiveBarConfig& c);

}  // namespace kinhaptics::mechanisms
