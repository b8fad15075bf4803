#pragma once
// Private to cli/: the flags that set parameters of a linkage's simulation (`--lengths`, `--joint-limits`,
// `--margin`, `--behaviour`, `plot friction --c/--f1/--f2`, `plot limit-index --joint-limits`) go through the
// parameter table's rows
// (scenes/params.h), so that a bad value's line names the row's key and unit, as the scene loader's does:
//   kinhaptics: --lengths: serial.l2: expected a number [m] ('abc' is not a number)
// The value's range is checked afterwards by the mechanism's or engine's validators, which name the same keys.
#include <array>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "cli_verbs.h"
#include "kinhaptics/engine/simulation.h"
#include "kinhaptics/scenes/runner.h"

namespace kinhaptics::cli {

/// The rows one flag sets, in the order its comma-separated values come.
using FlagKeys = std::span<const std::string_view>;
/// The keys of the table's rows of one parameter of a linkage of kind k, in the table's order: a serial arm's
/// lengths (serial.l1, serial.l2), its two stops, a shared row (kBehaviour: simulation.behaviour).
FlagKeys KeysOf(mechanisms::ParamId id, engine::MechanismKind k = engine::MechanismKind::kSerial);
/// Throws std::invalid_argument with the linkage's fault said with its scene key (scenes::FaultText) when it
/// is invalid.
void CheckLinkage(const mechanisms::Linkage& l);

/// Sets the rows `keys` of p from a flag's text: one comma-separated number per kNumber row, two (MIN,MAX)
/// per kLimits row, one word for a kChoice row. `least` > 0: the first `least` rows may be given alone (the
/// others keep their values); 0: every row must be given. Throws CLI::ValidationError naming the flag, the
/// row's key and unit, and the value as typed. p's linkage must be the one the keys name (serial.* / fivebar.*).
void SetRowsFromFlag(const std::string& flag, FlagKeys keys, const std::string& text, engine::SimulationParams& p,
                     std::size_t least = 0);

/// A flag's help that says which keys it sets: "L1,L2 [m] (sets serial.l1, serial.l2 [m])".
std::string KeysHelp(std::string_view what, FlagKeys keys);

/// The rows of a linkage's geometry flags, by kind: `--lengths` (serial L1,L2; five-bar L0..L4) and map's
/// `--joint-limits` and `--margin`.
struct LinkageFlagKeys {
  FlagKeys lengths, limits, margin;
  std::string_view lengths_what;  ///< what `--lengths` takes, for its help: "L1,L2 [m]"
};
LinkageFlagKeys LinkageFlagKeysOf(engine::MechanismKind kind);

/// Adds a kind's `--lengths` flag to cmd, read into *lengths, with the help naming its keys
/// ("L1,L2 [m] (sets serial.l1, serial.l2 [m])"); the caller makes it required or gives it a default.
CLI::Option* AddLengthsFlag(CLI::App* cmd, engine::MechanismKind kind, std::string& lengths);

/// Adds a verb with one subcommand per mechanism (`VERB serial`, `VERB fivebar`; exactly one of them given),
/// helps[Index(kind)] the help of each. Each subcommand gets its own Args (which hold `std::string lengths`),
/// the kind's required `--lengths` flag first, then what add(cmd, kind, args) adds.
template <class Args, class Add>
void AddMechanismVerb(CLI::App& app, const char* verb, const char* help, const std::array<const char*, 2>& helps,
                      const Add& add) {
  auto* cmd = app.add_subcommand(verb, help);
  cmd->require_subcommand(1);
  for (const engine::MechanismKind kind : {engine::MechanismKind::kSerial, engine::MechanismKind::kFiveBar}) {
    auto* sub = cmd->add_subcommand(std::string(mechanisms::ToString(kind)), helps[mechanisms::Index(kind)]);
    auto args = std::make_shared<Args>();
    AddLengthsFlag(sub, kind, args->lengths)->required();
    add(sub, kind, args);
  }
}

/// The default parameters of a kind's linkage with every length of `--lengths TEXT` set through the table
/// (SetRowsFromFlag); not validated: each verb validates where its other flags' errors come first.
engine::SimulationParams ParamsWithLengths(engine::MechanismKind kind, const std::string& lengths);

/// A CLI11 check for a kChoice row's flag (`run --behaviour`): "" when text is one of the row's words, else
/// "simulation.behaviour: expected \"kinematic\" or \"dynamic\" (got 'fast')".
std::string CheckChoiceFlag(std::string_view key, const std::string& text);

/// The run options that `run`, `compare` and `plot trajectory` share: the case's name, and the mechanism
/// ("serial" or "fivebar", already checked by the flag) and behaviour (through the table's row) when given.
scenes::RunOptions CaseRunOptions(const std::string& case_name, const std::string& mechanism,
                                  const std::string& behaviour);

}  // namespace kinhaptics::cli
