#pragma once
// Private to cli/: the flags that set parameters of a linkage's simulation (`--lengths`, `--joint-limits`,
// `--margin`, `--behaviour`, `plot friction --c/--f1/--f2`) go through the parameter table's rows
// (scenes/params.h), so that a bad value's line names the row's key and unit, as the scene loader's does:
//   kinhaptics: --lengths: serial.l2: expected a number [m] ('abc' is not a number)
// The value's range is checked afterwards by the mechanism's or engine's validators, which name the same keys.
#include <span>
#include <string>
#include <string_view>

#include "cli_verbs.h"
#include "kinhaptics/engine/simulation.h"

namespace kinhaptics::cli {

/// The rows one flag sets, in the order its comma-separated values come.
using FlagKeys = std::span<const std::string_view>;
inline constexpr std::string_view kSerialLengths[] = {"serial.l1", "serial.l2"};
inline constexpr std::string_view kFiveBarLengths[] = {"fivebar.l0", "fivebar.l1", "fivebar.l2", "fivebar.l3",
                                                       "fivebar.l4"};
inline constexpr std::string_view kSerialLimits[] = {"serial.theta1_limits", "serial.theta2_limits"};
inline constexpr std::string_view kFiveBarLimits[] = {"fivebar.theta1_limits", "fivebar.theta2_limits"};
inline constexpr std::string_view kSerialMargin[] = {"serial.limit_margin"};
inline constexpr std::string_view kFiveBarMargin[] = {"fivebar.limit_margin"};
inline constexpr std::string_view kFrictionC[] = {"simulation.friction.c"};
inline constexpr std::string_view kFrictionF1[] = {"simulation.friction.f1"};
inline constexpr std::string_view kFrictionF2[] = {"simulation.friction.f2"};
inline constexpr std::string_view kBehaviour = "simulation.behaviour";

/// Sets the rows `keys` of p from a flag's text: one comma-separated number per kNumber row, two (MIN,MAX)
/// per kLimits row, one word for a kChoice row. `least` > 0: the first `least` rows may be given alone (the
/// others keep their values); 0: every row must be given. Throws CLI::ValidationError naming the flag, the
/// row's key and unit, and the value as typed. p's linkage must be the one the keys name (serial.* / fivebar.*).
void SetRowsFromFlag(const std::string& flag, FlagKeys keys, const std::string& text, engine::SimulationParams& p,
                     std::size_t least = 0);

/// A flag's help that says which keys it sets: "L1,L2 [m] (sets serial.l1, serial.l2 [m])".
std::string KeysHelp(std::string_view what, FlagKeys keys);

/// A CLI11 check for a kChoice row's flag (`run --behaviour`): "" when text is one of the row's words, else
/// "simulation.behaviour: expected \"kinematic\" or \"dynamic\" (got 'fast')".
std::string CheckChoiceFlag(std::string_view key, const std::string& text);

}  // namespace kinhaptics::cli
