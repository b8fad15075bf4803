#pragma once
/// The parameter table: one row per parameter of a linkage's simulation, under its one name, the scene
/// file's key (`simulation.coupler.stiffness`, `serial.theta1_limits`). The scene loader, the GUI's widgets,
/// the GUI script's `set`, the CLI's parameter flags and the validators' messages all use these keys;
/// scenes/README.md's key tables are checked against the rows (tests/scenes/params_test.cpp).
/// The accessors below are the one place above engine/ that knows where each parameter lives in
/// engine::SimulationParams: a change of its layout is fixed in params.cpp.

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kinhaptics/engine/simulation.h"

namespace kinhaptics::scenes {

/// Which linkage's parameters a row holds: `simulation.*` rows apply to both linkages (a scene's
/// [simulation] table); in the GUI each linkage has its own copy, set from its own tab.
enum class ParamScope { kBoth, kSerial, kFiveBar };
/// The linkage a scope's rows belong to; kBoth (every linkage's) gives the serial arm: ask for kBoth first.
mechanisms::MechanismKind ScopeKind(ParamScope scope);

/// What the value is.
enum class ParamType {
  kNumber,  ///< one double
  kMasses,  ///< one double per link (serial 2, five-bar 4), written as an array in a scene
  kLimits,  ///< a joint's stops [min, max], or none
  kChoice,  ///< one word of a fixed list (behaviour, rendering)
};

/// How the scene loader checks a value before the validators see it (the loader's own wording).
enum class ParamCheck {
  kPositive,     ///< > 0 ("must be > 0 [UNIT]")
  kNonNegative,  ///< >= 0
  kStep,         ///< > 0 and at most 0.01 s (the servo loop runs at 1 kHz)
  kDefiner,      ///< a number; the friction law's check (mechanisms::CheckFrictionLaw) follows
  kLimits,       ///< [min, max], min < max, max - min <= 2 pi
  kMasses,       ///< one positive mass per link
  kChoice,       ///< one of the row's choices
};

/// How the GUI shows a parameter.
struct ParamGui {
  const char* label;   ///< widget label, its unit as "[N]" or in the format ("%d" takes the link number for masses)
  double scale;        ///< shown = stored * scale (180 / pi: an angle stored in radians shown in degrees)
  double min, max;     ///< slider range, in shown units
  const char* format;  ///< printf format of the shown value ("%.0f N/m": the unit beside the value)
  bool editable;       ///< false: shown as text only (dt: the servo loop's step is fixed while it runs)
};

/// One row of the table.
struct ParamRow {
  std::string_view key;    ///< the scene file's key: "simulation.coupler.stiffness"
  std::string_view unit;   ///< stored unit, as scenes/README.md writes it ("N/m", "rad", "-")
  std::string_view range;  ///< valid values, in words ("> 0 and <= 10", "[1e-5, 0.01]")
  ParamType type;
  ParamScope scope;
  ParamCheck check;
  ParamGui gui;
  std::span<const std::string_view> choices;  ///< kChoice: the words, in the enum's order
  mechanisms::ParamId id;  ///< what the checks below scenes/ call it (with id_index: which link or joint)
  int id_index;            ///< the link of a length, the joint of a limit; -1 otherwise
  // Where it lives (use NumberOf / LimitOf / ChoiceOf): one of these is set, by the type.
  double& (*number)(engine::SimulationParams&, int index);
  mechanisms::JointLimit& (*limit)(engine::SimulationParams&);
  int (*get_choice)(const engine::SimulationParams&);
  void (*set_choice)(engine::SimulationParams&, int);
};

/// Every row, in the order a scene file's sections are read.
std::span<const ParamRow> ParamTable();
/// The row of a key ("serial.masses"; an index "serial.masses[1]" is not a key), nullptr when none.
const ParamRow* FindParam(std::string_view key);
/// The row of a parameter (a length's or a limit's index: which link or joint) of a linkage of kind k;
/// nullptr when that linkage has none (a five-bar's l0 of a serial arm).
const ParamRow* RowOf(mechanisms::ParamId id, int index, engine::MechanismKind k);
/// The key of a parameter that both linkages share (kBehaviour, kDt, kCouplerStiffness, ...):
/// KeyOf(kDt) is "simulation.dt".
std::string_view KeyOf(mechanisms::ParamId id);
/// A check's fault, said with the scene's key: "serial.masses[1] must be > 0 and finite [kg], got 0",
/// "fivebar.l0 to fivebar.l4 (l0 ...) cannot assemble: ...", "case.obstacles[0].radius must be ...".
std::string FaultText(const mechanisms::ParamFault& fault, engine::MechanismKind k);
/// Where a fault is said: the key ("serial.masses[1]"; for the lengths together, the linkage's section
/// "fivebar"), and the rest of the sentence.
struct FaultPlace {
  std::string key;
  std::string what;
};
FaultPlace PlaceOf(const mechanisms::ParamFault& fault, engine::MechanismKind k);
/// The rows whose key lies directly in section ("simulation.coupler": stiffness, damping).
std::vector<const ParamRow*> ParamsIn(std::string_view section);
/// The last part of a key ("stiffness" of "simulation.coupler.stiffness").
std::string_view ParamName(const ParamRow& row);
/// Links of a kMasses row (serial 2, five-bar 4); 1 for the other types.
int ParamCount(const ParamRow& row);

/// Where the value lives in p: kNumber (index 0) and kMasses (index = link).
double& NumberOf(const ParamRow& row, engine::SimulationParams& p, int index = 0);
double NumberOf(const ParamRow& row, const engine::SimulationParams& p, int index = 0);
/// kLimits: the joint's stops.
mechanisms::JointLimit& LimitOf(const ParamRow& row, engine::SimulationParams& p);
const mechanisms::JointLimit& LimitOf(const ParamRow& row, const engine::SimulationParams& p);
/// kChoice: the index of the current word in row.choices, and setting it (false: not a word of the row).
int ChoiceOf(const ParamRow& row, const engine::SimulationParams& p);
bool SetChoice(const ParamRow& row, engine::SimulationParams& p, std::string_view word);

/// Sets a row (index: the link of a kMasses row, -1 for all of them) from text as a person types it, in the
/// row's stored unit: a number; masses "M1,M2[,M3,M4]" (or one number with an index); stops "MIN,MAX" or
/// "[MIN,MAX]" in radians, or "off"; a word of the row's choices. Only the form is checked here (not the
/// range: engine::Validate does that). Returns "KEY: expected ..., got 'TEXT'" when the text is no value.
std::optional<std::string> SetFromText(const ParamRow& row, int index, engine::SimulationParams& p,
                                       const std::string& text);

/// A key as a script or flag writes it: "serial.masses[1]" -> the row and index 1; "serial.l1" -> index -1.
struct ParamRef {
  const ParamRow* row = nullptr;
  int index = -1;
};
std::optional<ParamRef> ParseParamKey(std::string_view key);

/// The names the GUI's scripts took before the table (`serial.K`, `fivebar.limit1_deg`), no longer keys: the
/// one line that names the old name and its key, "'serial.K' is no longer a key: use
/// 'simulation.coupler.stiffness VALUE serial'" ("..._IN_RADIANS" where the old name took degrees); nullopt for
/// any other name.
std::optional<std::string> RenamedKeyError(std::string_view name);

}  // namespace kinhaptics::scenes
