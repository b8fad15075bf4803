// The CLI's parameter flags through the parameter table (cli_params.h).
#include "cli_params.h"

#include <algorithm>
#include <cassert>
#include <map>
#include <stdexcept>
#include <vector>

#include "kinhaptics/scenes/params.h"
#include "kinhaptics/text/number_text.h"

namespace kinhaptics::cli {
using scenes::FaultText;
using scenes::FindParam;
using scenes::LimitOf;
using scenes::NumberOf;
using scenes::ParamRow;
using scenes::ParamTable;
using scenes::ParamType;
using scenes::RowOf;
using scenes::RunOptions;
using scenes::SetChoice;
using text::ParseNumberText;
using text::SplitList;
namespace {

const ParamRow& Row(std::string_view key) {
  const ParamRow* row = FindParam(key);
  assert(row != nullptr && "a flag names a key that is not in the parameter table");
  return *row;
}

// Numbers (or words) a row takes from the flag's list.
std::size_t PartsOf(const ParamRow& row) { return row.type == ParamType::kLimits ? 2 : 1; }

// "[m]"; a word (kChoice) has no unit.
std::string Unit(const ParamRow& row) {
  if (row.type == ParamType::kChoice) return std::string();
  std::string s = "[";
  s += row.unit;
  s += "]";
  return s;
}

// "serial.l1, serial.l2 [m]"; the unit once when all rows share it, else after each key.
std::string KeysText(FlagKeys keys) {
  std::string unit;
  bool same = true;
  for (std::string_view k : keys) {
    const std::string u = Unit(Row(k));
    if (unit.empty()) unit = u;
    same = same && u == unit;
  }
  std::string s;
  for (std::string_view k : keys) {
    if (!s.empty()) s += ", ";
    s += k;
    if (!same && !Unit(Row(k)).empty()) {
      s += " ";
      s += Unit(Row(k));
    }
  }
  if (same && !unit.empty()) {
    s += " ";
    s += unit;
  }
  return s;
}

double Number(const std::string& flag, const ParamRow& row, std::string_view part, const char* what) {
  std::string why;
  const std::optional<double> v = ParseNumberText(part, &why);
  if (!v) {
    std::string msg(row.key);
    msg += ": expected ";
    msg += what;
    msg += " ";
    msg += Unit(row);
    msg += " (";
    msg += why;
    msg += ")";
    throw CLI::ValidationError(flag, msg);
  }
  return *v;
}

}  // namespace

void CheckLinkage(const mechanisms::Linkage& l) {
  if (auto e = mechanisms::Validate(l)) throw std::invalid_argument(FaultText(*e, mechanisms::Kind(l)));
}

FlagKeys KeysOf(mechanisms::ParamId id, engine::MechanismKind k) {
  using Kind = engine::MechanismKind;
  static const std::map<std::pair<mechanisms::ParamId, Kind>, std::vector<std::string_view>> keys = [] {
    std::map<std::pair<mechanisms::ParamId, Kind>, std::vector<std::string_view>> out;
    for (const ParamRow& row : ParamTable()) {
      for (Kind kind : {Kind::kSerial, Kind::kFiveBar}) {
        if (RowOf(row.id, row.id_index, kind) == &row) out[{row.id, kind}].push_back(row.key);
      }
    }
    return out;
  }();
  const auto it = keys.find({id, k});
  assert(it != keys.end());
  return it->second;
}

void SetRowsFromFlag(const std::string& flag, FlagKeys keys, const std::string& text, engine::SimulationParams& p,
                     std::size_t least) {
  const std::vector<std::string_view> parts = SplitList(text);
  // How many parts each admissible count of rows takes: all the rows, or the first `least`.
  std::size_t all = 0, first = 0, i = 0;
  for (std::string_view k : keys) {
    const std::size_t n = PartsOf(Row(k));
    all += n;
    if (i++ < least) first += n;
  }
  if (parts.size() != all && (least == 0 || parts.size() != first)) {
    std::string msg = "expected ";
    if (least > 0 && first != all) {
      msg += std::to_string(first);
      msg += " or ";
    }
    msg += std::to_string(all);
    msg += " comma-separated values (";
    msg += KeysText(keys);
    msg += "), got ";
    msg += std::to_string(parts.size());
    msg += " in '";
    msg += text;
    msg += "'";
    throw CLI::ValidationError(flag, msg);
  }
  std::size_t at = 0;
  for (std::string_view k : keys) {
    if (at >= parts.size()) break;
    const ParamRow& row = Row(k);
    switch (row.type) {
      case ParamType::kNumber:
        NumberOf(row, p) = Number(flag, row, parts[at], "a number");
        break;
      case ParamType::kLimits: {
        const double lo = Number(flag, row, parts[at], "MIN,MAX");
        const double hi = Number(flag, row, parts[at + 1], "MIN,MAX");
        LimitOf(row, p) = {true, lo, hi};
        break;
      }
      case ParamType::kChoice:
        if (const std::string e = CheckChoiceFlag(row.key, std::string(parts[at])); !e.empty()) {
          throw CLI::ValidationError(flag, e);
        }
        SetChoice(row, p, parts[at]);
        break;
      case ParamType::kMasses:
        assert(false && "no flag sets masses");
        break;
    }
    at += PartsOf(row);
  }
}

std::string KeysHelp(std::string_view what, FlagKeys keys) {
  std::string s(what);
  s += " (sets ";
  s += KeysText(keys);
  s += ")";
  return s;
}

LinkageFlagKeys LinkageFlagKeysOf(engine::MechanismKind kind) {
  using mechanisms::ParamId;
  static constexpr const char* kLengthsText[2] = {"L1,L2 [m]", "L0,L1,L2,L3,L4 [m]"};  // by mechanisms::Index
  return {KeysOf(ParamId::kLength, kind), KeysOf(ParamId::kJointLimit, kind), KeysOf(ParamId::kLimitMargin, kind),
          kLengthsText[mechanisms::Index(kind)]};
}

CLI::Option* AddLengthsFlag(CLI::App* cmd, engine::MechanismKind kind, std::string& lengths) {
  const LinkageFlagKeys keys = LinkageFlagKeysOf(kind);
  return cmd->add_option("--lengths", lengths, KeysHelp(keys.lengths_what, keys.lengths));
}

engine::SimulationParams ParamsWithLengths(engine::MechanismKind kind, const std::string& lengths) {
  engine::SimulationParams p;
  p.linkage = mechanisms::DefaultLinkage(kind);
  SetRowsFromFlag("--lengths", LinkageFlagKeysOf(kind).lengths, lengths, p);
  return p;
}

std::string CheckChoiceFlag(std::string_view key, const std::string& text) {
  const ParamRow& row = Row(key);
  for (std::string_view word : row.choices) {
    if (text == word) return std::string();
  }
  std::string msg(row.key);
  msg += ": expected ";
  msg += row.range;
  msg += " (got '";
  msg += text;
  msg += "')";
  return msg;
}

RunOptions CaseRunOptions(const std::string& case_name, const std::string& mechanism, const std::string& behaviour) {
  RunOptions o;
  o.case_name = case_name;
  if (!mechanism.empty()) {
    o.mechanism = mechanisms::ParseMechanismKind(mechanism).value_or(engine::MechanismKind::kFiveBar);
  }
  if (!behaviour.empty()) {
    engine::SimulationParams params;
    SetRowsFromFlag("--behaviour", KeysOf(mechanisms::ParamId::kBehaviour), behaviour, params);
    o.behaviour = params.behaviour;
  }
  return o;
}

}  // namespace kinhaptics::cli
