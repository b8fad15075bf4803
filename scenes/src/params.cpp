// The parameter table (params.h): the rows, and the one place that knows where each lives in SimulationParams.
#include "kinhaptics/scenes/params.h"

#include <array>
#include <cassert>
#include <cmath>
#include <sstream>

#include "kinhaptics/text/number_text.h"

namespace kinhaptics::scenes {
using text::ParseNumberList;
using text::ParseNumberText;
using text::ParseWholeNumber;
namespace {

using engine::SimulationParams;
using mechanisms::JointLimit;

constexpr double kDeg = mechanisms::kDegPerRad;

// In the enums' order (kKinematic, kDynamic; kInside, kOutside, kComposed): a word's index is its enumerator.
constexpr std::array<std::string_view, 2> kBehaviours = {"kinematic", "dynamic"};
constexpr std::array<std::string_view, 3> kRenderings = {"inside", "outside", "composed"};

using NumberRef = double& (*)(SimulationParams&, int);
using LimitRef = JointLimit& (*)(SimulationParams&);

using Id = mechanisms::ParamId;

constexpr ParamRow Number(Id id, int index, std::string_view key, std::string_view unit, std::string_view range,
                          ParamScope scope, ParamCheck check, ParamGui gui, NumberRef ref) {
  return {key, unit, range, ParamType::kNumber, scope, check, gui, {}, id, index, ref, nullptr, nullptr, nullptr};
}
constexpr ParamRow Masses(Id id, int index, std::string_view key, ParamScope scope, ParamGui gui) {
  return {key,
          "kg",
          "each > 0",
          ParamType::kMasses,
          scope,
          ParamCheck::kMasses,
          gui,
          {},
          id,
          index,
          [](SimulationParams& p, int i) -> double& { return p.physics.mass[static_cast<std::size_t>(i)]; },
          nullptr,
          nullptr,
          nullptr};
}
constexpr ParamRow Limits(Id id, int index, std::string_view key, ParamScope scope, ParamGui gui, LimitRef ref) {
  return {key,
          "rad",
          "[min, max], min < max, max - min <= 2 pi, or absent",
          ParamType::kLimits,
          scope,
          ParamCheck::kLimits,
          gui,
          {},
          id,
          index,
          nullptr,
          ref,
          nullptr,
          nullptr};
}

constexpr ParamGui kLength(const char* label) { return {label, 1.0, 0.02, 0.40, "%.3f m", true}; }
constexpr ParamGui kLimitGui(const char* label) { return {label, kDeg, -360.0, 360.0, "%.1f", true}; }
constexpr ParamGui kMarginGui = {"margin w [deg]", kDeg, 0.5, 60.0, "%.1f", true};
constexpr ParamGui kMassGui = {"mass %d", 1.0, 0.005, 0.5, "%.3f kg", true};
constexpr ParamGui kDampingGui = {"joint B_j", 1.0, 0.0, 0.05, "%.4f N*m*s/rad", true};
constexpr ParamGui kFrictionGui = {"joint friction", 1.0, 0.0, 0.01, "%.4f N*m", true};

constexpr ParamScope kBoth = ParamScope::kBoth;
constexpr ParamScope kSer = ParamScope::kSerial;
constexpr ParamScope kFive = ParamScope::kFiveBar;
constexpr ParamCheck kPos = ParamCheck::kPositive;
constexpr ParamCheck kNonNeg = ParamCheck::kNonNegative;

// The order is the scene loader's (which error a file with two gets first) and the README's.
const ParamRow kRows[] = {
    {"simulation.behaviour",
     "-",
     "\"kinematic\" or \"dynamic\"",
     ParamType::kChoice,
     kBoth,
     ParamCheck::kChoice,
     {"behaviour", 1, 0, 0, "", true},
     kBehaviours,
     Id::kBehaviour,
     -1,
     nullptr,
     nullptr,
     [](const SimulationParams& p) { return static_cast<int>(p.behaviour); },
     [](SimulationParams& p, int i) { p.behaviour = static_cast<engine::Behaviour>(i); }},
    {"simulation.rendering",
     "-",
     "\"inside\", \"outside\" or \"composed\"",
     ParamType::kChoice,
     kBoth,
     ParamCheck::kChoice,
     {"rendering", 1, 0, 0, "", true},
     kRenderings,
     Id::kRendering,
     -1,
     nullptr,
     nullptr,
     [](const SimulationParams& p) { return static_cast<int>(p.rendering); },
     [](SimulationParams& p, int i) { p.rendering = static_cast<mechanisms::RenderingMode>(i); }},
    Number(Id::kDt, -1, "simulation.dt", "s", "[1e-5, 0.01]", kBoth, ParamCheck::kStep,
           {"dt", 1e3, 0.01, 10, "%.3f ms", false}, [](SimulationParams& p, int) -> double& { return p.dt; }),
    Number(Id::kFrictionStiffness, -1, "simulation.friction_stiffness", "N/m", "> 0", kBoth, kPos,
           {"anchor K_f", 1, 100, 10000, "%.0f N/m", true},
           [](SimulationParams& p, int) -> double& { return p.friction_stiffness; }),
    Number(Id::kCouplerStiffness, -1, "simulation.coupler.stiffness", "N/m", "> 0", kBoth, kPos,
           {"coupler K_c", 1, 10, 5000, "%.0f N/m", true},
           [](SimulationParams& p, int) -> double& { return p.coupler.stiffness; }),
    Number(Id::kCouplerDamping, -1, "simulation.coupler.damping", "N*s/m", ">= 0", kBoth, kNonNeg,
           {"coupler B_c", 1, 0, 20, "%.2f N*s/m", true},
           [](SimulationParams& p, int) -> double& { return p.coupler.damping; }),
    Number(Id::kFrictionC, -1, "simulation.friction.c", "N", ">= 0", kBoth, kNonNeg, {"c [N]", 1, 0, 5, "%.2f", true},
           [](SimulationParams& p, int) -> double& { return p.friction.c; }),
    Number(Id::kFrictionF1, -1, "simulation.friction.f1", "-", "(0, 1]", kBoth, ParamCheck::kDefiner,
           {"f1", 1, 0, 1, "%.3f", true}, [](SimulationParams& p, int) -> double& { return p.friction.f1; }),
    Number(Id::kFrictionF2, -1, "simulation.friction.f2", "-", "[0, f1)", kBoth, ParamCheck::kDefiner,
           {"f2", 1, 0, 1, "%.3f", true}, [](SimulationParams& p, int) -> double& { return p.friction.f2; }),
    Number(Id::kLength, 0, "serial.l1", "m", "> 0 and <= 10", kSer, kPos, kLength("L1"),
           [](SimulationParams& p, int) -> double& { return std::get<mechanisms::SerialArm>(p.linkage).l1; }),
    Number(Id::kLength, 1, "serial.l2", "m", "> 0 and <= 10", kSer, kPos, kLength("L2"),
           [](SimulationParams& p, int) -> double& { return std::get<mechanisms::SerialArm>(p.linkage).l2; }),
    Limits(Id::kJointLimit, 0, "serial.theta1_limits", kSer, kLimitGui("limit on joint 1"),
           [](SimulationParams& p) -> JointLimit& { return std::get<mechanisms::SerialArm>(p.linkage).limits[0]; }),
    Limits(Id::kJointLimit, 1, "serial.theta2_limits", kSer, kLimitGui("limit on joint 2"),
           [](SimulationParams& p) -> JointLimit& { return std::get<mechanisms::SerialArm>(p.linkage).limits[1]; }),
    Number(Id::kLimitMargin, -1, "serial.limit_margin", "rad", "> 0", kSer, kPos, kMarginGui,
           [](SimulationParams& p, int) -> double& { return std::get<mechanisms::SerialArm>(p.linkage).limit_margin; }),
    Masses(Id::kMass, -1, "serial.masses", kSer, kMassGui),
    Number(Id::kJointDamping, -1, "serial.joint_damping", "N*m*s/rad", ">= 0", kSer, kNonNeg, kDampingGui,
           [](SimulationParams& p, int) -> double& { return p.physics.joint_damping; }),
    Number(Id::kJointFriction, -1, "serial.joint_friction", "N*m", ">= 0", kSer, kNonNeg, kFrictionGui,
           [](SimulationParams& p, int) -> double& { return p.physics.joint_friction; }),
    Number(Id::kLength, 0, "fivebar.l0", "m", "> 0 and <= 10", kFive, kPos, kLength("L0"),
           [](SimulationParams& p, int) -> double& { return std::get<mechanisms::FiveBar>(p.linkage).l0; }),
    Number(Id::kLength, 1, "fivebar.l1", "m", "> 0 and <= 10", kFive, kPos, kLength("L1"),
           [](SimulationParams& p, int) -> double& { return std::get<mechanisms::FiveBar>(p.linkage).l1; }),
    Number(Id::kLength, 2, "fivebar.l2", "m", "> 0 and <= 10", kFive, kPos, kLength("L2"),
           [](SimulationParams& p, int) -> double& { return std::get<mechanisms::FiveBar>(p.linkage).l2; }),
    Number(Id::kLength, 3, "fivebar.l3", "m", "> 0 and <= 10", kFive, kPos, kLength("L3"),
           [](SimulationParams& p, int) -> double& { return std::get<mechanisms::FiveBar>(p.linkage).l3; }),
    Number(Id::kLength, 4, "fivebar.l4", "m", "> 0 and <= 10", kFive, kPos, kLength("L4"),
           [](SimulationParams& p, int) -> double& { return std::get<mechanisms::FiveBar>(p.linkage).l4; }),
    Limits(Id::kJointLimit, 0, "fivebar.theta1_limits", kFive, kLimitGui("limit on joint 1"),
           [](SimulationParams& p) -> JointLimit& { return std::get<mechanisms::FiveBar>(p.linkage).limits[0]; }),
    Limits(Id::kJointLimit, 1, "fivebar.theta2_limits", kFive, kLimitGui("limit on joint 2"),
           [](SimulationParams& p) -> JointLimit& { return std::get<mechanisms::FiveBar>(p.linkage).limits[1]; }),
    Number(Id::kLimitMargin, -1, "fivebar.limit_margin", "rad", "> 0", kFive, kPos, kMarginGui,
           [](SimulationParams& p, int) -> double& { return std::get<mechanisms::FiveBar>(p.linkage).limit_margin; }),
    Masses(Id::kMass, -1, "fivebar.masses", kFive, kMassGui),
    Number(Id::kJointDamping, -1, "fivebar.joint_damping", "N*m*s/rad", ">= 0", kFive, kNonNeg, kDampingGui,
           [](SimulationParams& p, int) -> double& { return p.physics.joint_damping; }),
    Number(Id::kJointFriction, -1, "fivebar.joint_friction", "N*m", ">= 0", kFive, kNonNeg, kFrictionGui,
           [](SimulationParams& p, int) -> double& { return p.physics.joint_friction; }),
};

// The names the GUI's scripts used before the table: the linkage's tab they set, and whether they took degrees.
struct Renamed {
  std::string_view old_name;
  std::string_view key;
  ParamScope linkage;
  bool degrees;
};
constexpr Renamed kRenamed[] = {
    {"serial.K", "simulation.coupler.stiffness", kSer, false},
    {"serial.B", "simulation.coupler.damping", kSer, false},
    {"serial.c", "simulation.friction.c", kSer, false},
    {"serial.f1", "simulation.friction.f1", kSer, false},
    {"serial.f2", "simulation.friction.f2", kSer, false},
    {"serial.rendering", "simulation.rendering", kSer, false},
    {"serial.behaviour", "simulation.behaviour", kSer, false},
    {"serial.limit1_deg", "serial.theta1_limits", kSer, true},
    {"serial.limit2_deg", "serial.theta2_limits", kSer, true},
    {"serial.margin_deg", "serial.limit_margin", kSer, true},
    {"fivebar.K", "simulation.coupler.stiffness", kFive, false},
    {"fivebar.B", "simulation.coupler.damping", kFive, false},
    {"fivebar.c", "simulation.friction.c", kFive, false},
    {"fivebar.f1", "simulation.friction.f1", kFive, false},
    {"fivebar.f2", "simulation.friction.f2", kFive, false},
    {"fivebar.rendering", "simulation.rendering", kFive, false},
    {"fivebar.behaviour", "simulation.behaviour", kFive, false},
    {"fivebar.limit1_deg", "fivebar.theta1_limits", kFive, true},
    {"fivebar.limit2_deg", "fivebar.theta2_limits", kFive, true},
    {"fivebar.margin_deg", "fivebar.limit_margin", kFive, true},
};

std::string Expected(const ParamRow& row, const std::string& what, const std::string& text) {
  std::string s(row.key);
  s += ": expected ";
  s += what;
  s += ", got '";
  s += text;
  s += "'";
  return s;
}

// "a,b,c" or "[a, b, c]" (no spaces inside a script token, but a flag may have them) -> numbers; nullopt when
// a part is no finite number.
std::optional<std::vector<double>> NumberList(std::string_view t) {
  if (t.size() >= 2 && t.front() == '[' && t.back() == ']') t = t.substr(1, t.size() - 2);
  std::string why;
  return ParseNumberList(t, &why);
}

}  // namespace

std::span<const ParamRow> ParamTable() { return kRows; }

const ParamRow* FindParam(std::string_view key) {
  for (const ParamRow& r : kRows) {
    if (r.key == key) return &r;
  }
  return nullptr;
}

const ParamRow* RowOf(mechanisms::ParamId id, int index, engine::MechanismKind k) {
  const ParamScope own = k == engine::MechanismKind::kSerial ? ParamScope::kSerial : ParamScope::kFiveBar;
  for (const ParamRow& r : kRows) {
    if (r.id == id && (r.scope == ParamScope::kBoth || r.scope == own) && (r.id_index < 0 || r.id_index == index)) {
      return &r;
    }
  }
  return nullptr;
}

std::string_view KeyOf(mechanisms::ParamId id) {
  for (const ParamRow& r : kRows) {
    if (r.id == id && r.scope == ParamScope::kBoth) return r.key;
  }
  assert(false && "KeyOf: a parameter of one linkage has one key per linkage (RowOf)");
  return {};
}

FaultPlace PlaceOf(const mechanisms::ParamFault& fault, engine::MechanismKind k) {
  using mechanisms::ParamId;
  if (fault.id == ParamId::kObstacle) {
    // Not a parameter of the table: a case's own key, "case.obstacles[i].radius".
    if (fault.index < 0) return {"case.obstacles", fault.what};
    const std::size_t space = fault.what.find(' ');
    return {"case.obstacles[" + std::to_string(fault.index) + "]." + fault.what.substr(0, space),
            space == std::string::npos ? std::string() : fault.what.substr(space + 1)};
  }
  if (fault.id == ParamId::kLength && fault.index < 0) {
    // The lengths together: "fivebar.l0 to fivebar.l4 ...".
    const ParamRow* first = RowOf(ParamId::kLength, 0, k);
    const ParamRow* last = first;
    for (int i = 1; const ParamRow* r = RowOf(ParamId::kLength, i, k); ++i) last = r;
    return {std::string(first->key), "to " + std::string(last->key) + " " + fault.what};
  }
  const ParamRow* row = RowOf(fault.id, fault.index, k);
  assert(row != nullptr);
  std::string key(row->key);
  if (row->type == ParamType::kMasses && fault.index >= 0) {
    key += '[';
    key += std::to_string(fault.index);
    key += ']';
  }
  return {key, fault.what};
}

std::string FaultText(const mechanisms::ParamFault& fault, engine::MechanismKind k) {
  const FaultPlace at = PlaceOf(fault, k);
  return at.what.empty() ? at.key : at.key + " " + at.what;
}

std::vector<const ParamRow*> ParamsIn(std::string_view section) {
  std::vector<const ParamRow*> out;
  for (const ParamRow& r : kRows) {
    const std::size_t dot = r.key.rfind('.');
    if (r.key.substr(0, dot) == section) out.push_back(&r);
  }
  return out;
}

std::string_view ParamName(const ParamRow& row) { return row.key.substr(row.key.rfind('.') + 1); }

mechanisms::MechanismKind ScopeKind(ParamScope scope) {
  return scope == ParamScope::kFiveBar ? mechanisms::MechanismKind::kFiveBar : mechanisms::MechanismKind::kSerial;
}

int ParamCount(const ParamRow& row) {
  if (row.type != ParamType::kMasses) return 1;
  return mechanisms::LinkCount(ScopeKind(row.scope));
}

double& NumberOf(const ParamRow& row, SimulationParams& p, int index) {
  assert(row.number != nullptr && index >= 0 && index < ParamCount(row));
  return row.number(p, index);
}
double NumberOf(const ParamRow& row, const SimulationParams& p, int index) {
  return NumberOf(row, const_cast<SimulationParams&>(p), index);  // the accessor only points into p
}
JointLimit& LimitOf(const ParamRow& row, SimulationParams& p) {
  assert(row.limit != nullptr);
  return row.limit(p);
}
const JointLimit& LimitOf(const ParamRow& row, const SimulationParams& p) {
  return LimitOf(row, const_cast<SimulationParams&>(p));
}
int ChoiceOf(const ParamRow& row, const SimulationParams& p) {
  assert(row.get_choice != nullptr);
  return row.get_choice(p);
}
bool SetChoice(const ParamRow& row, SimulationParams& p, std::string_view word) {
  for (std::size_t i = 0; i < row.choices.size(); ++i) {
    if (row.choices[i] == word) {
      row.set_choice(p, static_cast<int>(i));
      return true;
    }
  }
  return false;
}

std::optional<std::string> SetFromText(const ParamRow& row, int index, SimulationParams& p, const std::string& text) {
  switch (row.type) {
    case ParamType::kNumber:
    case ParamType::kMasses: {
      if (row.type == ParamType::kMasses && index < 0) {
        const auto v = NumberList(text);
        const int n = ParamCount(row);
        if (!v || static_cast<int>(v->size()) != n) {
          return Expected(row, std::to_string(n) + " masses M1,...[kg]", text);
        }
        for (int i = 0; i < n; ++i) NumberOf(row, p, i) = (*v)[static_cast<std::size_t>(i)];
        return std::nullopt;
      }
      std::string why;
      const auto v = ParseNumberText(text, &why);
      if (!v) return Expected(row, "a number", text);
      NumberOf(row, p, std::max(0, index)) = *v;
      return std::nullopt;
    }
    case ParamType::kLimits: {
      JointLimit& lim = LimitOf(row, p);
      if (text == "off") {
        lim.enabled = false;
        return std::nullopt;
      }
      const auto v = NumberList(text);
      if (!v || v->size() != 2) return Expected(row, "MIN,MAX [rad] or off", text);
      lim = {true, (*v)[0], (*v)[1]};
      return std::nullopt;
    }
    case ParamType::kChoice: {
      if (SetChoice(row, p, text)) return std::nullopt;
      std::string words;
      for (std::size_t i = 0; i < row.choices.size(); ++i) {
        if (i > 0) words += i + 1 == row.choices.size() ? " or " : ", ";
        words += row.choices[i];
      }
      return Expected(row, words, text);
    }
  }
  return Expected(row, "a value", text);
}

std::optional<ParamRef> ParseParamKey(std::string_view key) {
  ParamRef ref;
  std::string_view name = key;
  if (const std::size_t open = key.find('['); open != std::string_view::npos) {
    if (key.back() != ']') return std::nullopt;
    const std::string_view digits = key.substr(open + 1, key.size() - open - 2);
    if (digits.empty() || digits.size() > 2 || digits.find_first_not_of("0123456789") != std::string::npos) {
      return std::nullopt;
    }
    ref.index = *ParseWholeNumber(digits);
    name = key.substr(0, open);
  }
  ref.row = FindParam(name);
  if (ref.row == nullptr) return std::nullopt;
  if (ref.index >= 0 && (ref.row->type != ParamType::kMasses || ref.index >= ParamCount(*ref.row))) {
    return std::nullopt;
  }
  return ref;
}

std::optional<std::string> RenamedKeyError(std::string_view name) {
  for (const Renamed& r : kRenamed) {
    if (r.old_name != name) continue;
    std::string s = "'";
    s += r.old_name;
    s += "' is no longer a key: use '";
    s += r.key;
    s += r.degrees ? " VALUE_IN_RADIANS" : " VALUE";
    if (FindParam(r.key)->scope == ParamScope::kBoth) {
      s += ' ';
      s += mechanisms::ToString(ScopeKind(r.linkage));
    }
    s += "'";
    return s;
  }
  return std::nullopt;
}

}  // namespace kinhaptics::scenes
