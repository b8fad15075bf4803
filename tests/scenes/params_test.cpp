// Tests scenes/params.h, the parameter table: every row is a scene key that loads from a scene file,
// is documented in scenes/README.md with its unit, and every validator's message about it names its key.
#include "kinhaptics/scenes/params.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <regex>
#include <set>

#include "kinhaptics/scenes/scene.h"
#include "test_util.h"

namespace kinhaptics::scenes {
namespace {

using engine::SimulationParams;

std::string Text(double v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

SimulationParams ParamsOf(const ParamRow& row) {
  SimulationParams p;
  p.linkage = mechanisms::DefaultLinkage(row.scope == ParamScope::kFiveBar ? engine::MechanismKind::kFiveBar
                                                                           : engine::MechanismKind::kSerial);
  return p;
}

// A valid value other than the default, as TOML, and set into *want.
std::string SampleToml(const ParamRow& row, SimulationParams* want) {
  switch (row.type) {
    case ParamType::kNumber: {
      double& v = NumberOf(row, *want);
      v = v > 0 ? v * 1.25 : 0.001;
      return Text(v);
    }
    case ParamType::kMasses: {
      std::string s = "[";
      for (int i = 0; i < ParamCount(row); ++i) {
        double& m = NumberOf(row, *want, i);
        m = 0.05 + 0.01 * i;
        s += (i > 0 ? ", " : "") + Text(m);
      }
      return s + "]";
    }
    case ParamType::kLimits:
      LimitOf(row, *want) = {true, -1.0, 1.25};
      return "[-1.0, 1.25]";
    case ParamType::kChoice: {
      const int other = (ChoiceOf(row, *want) + 1) % static_cast<int>(row.choices.size());
      row.set_choice(*want, other);
      return "\"" + std::string(row.choices[static_cast<std::size_t>(other)]) + "\"";
    }
  }
  return {};
}

std::string Section(const ParamRow& row) { return std::string(row.key.substr(0, row.key.rfind('.'))); }

const SimulationParams& Loaded(const Scene& s, const ParamRow& row) {
  return row.scope == ParamScope::kFiveBar ? s.fivebar.params : s.serial.params;
}

bool SameValue(const ParamRow& row, const SimulationParams& a, const SimulationParams& b) {
  switch (row.type) {
    case ParamType::kNumber:
      return NumberOf(row, a) == NumberOf(row, b);
    case ParamType::kMasses:
      for (int i = 0; i < ParamCount(row); ++i) {
        if (NumberOf(row, a, i) != NumberOf(row, b, i)) return false;
      }
      return true;
    case ParamType::kLimits: {
      const auto& x = LimitOf(row, a);
      const auto& y = LimitOf(row, b);
      return x.enabled == y.enabled && x.min == y.min && x.max == y.max;
    }
    case ParamType::kChoice:
      return ChoiceOf(row, a) == ChoiceOf(row, b);
  }
  return false;
}

TEST(ParamsTest, EveryRowIsASceneKeyAndLoadsFromAScene) {
  ASSERT_GE(ParamTable().size(), 28u);
  for (const ParamRow& row : ParamTable()) {
    const std::string section = Section(row);
    const auto keys = SceneKeys(section);
    EXPECT_NE(std::find(keys.begin(), keys.end(), std::string(ParamName(row))), keys.end()) << row.key;
    SimulationParams want = ParamsOf(row);
    const std::string toml =
        "[" + section + "]\n" + std::string(ParamName(row)) + " = " + SampleToml(row, &want) + "\n";
    SceneResult r = ParseScene(toml, "row.toml");
    ASSERT_TRUE(std::holds_alternative<Scene>(r)) << toml << std::get<ParseError>(r).ToString();
    const Scene& s = std::get<Scene>(r);
    EXPECT_TRUE(SameValue(row, Loaded(s, row), want)) << row.key << " did not load from\n" << toml;
    EXPECT_FALSE(SameValue(row, Loaded(s, row), ParamsOf(row))) << row.key << ": the sample is the default";
    if (row.scope == ParamScope::kBoth) {
      EXPECT_TRUE(SameValue(row, s.fivebar.params, want)) << row.key;
    }
    EXPECT_EQ(FindParam(row.key), &row);
  }
}

// SceneKeys takes the parameters from the table: every level of a row's key is a key of the section above it
// ("simulation" at the top, "coupler" in [simulation], "stiffness" in [simulation.coupler]); a section's rows
// stand in the table's order, together; and no key is listed twice (a parameter listed again by hand would be).
TEST(ParamsTest, SceneKeysTakeEveryLevelOfEveryRowFromTheTable) {
  std::set<std::string> sections{""};
  for (const ParamRow& row : ParamTable()) {
    std::string section;
    std::string_view rest = row.key;
    while (true) {
      const std::size_t dot = rest.find('.');
      const std::string key(rest.substr(0, dot));
      const auto keys = SceneKeys(section);
      EXPECT_NE(std::find(keys.begin(), keys.end(), key), keys.end())
          << row.key << ": '" << key << "' is not a key of [" << section << "]";
      if (dot == std::string_view::npos) break;
      section += (section.empty() ? "" : ".") + key;
      sections.insert(section);
      rest.remove_prefix(dot + 1);
    }
  }
  EXPECT_EQ(sections.size(), 6u);  // "", simulation (and its coupler and friction), serial, fivebar
  for (const std::string& section : sections) {
    const auto keys = SceneKeys(section);
    const std::set<std::string> unique(keys.begin(), keys.end());
    EXPECT_EQ(unique.size(), keys.size()) << "[" << section << "] lists a key twice";
    // The rows directly in the section, in the table's order, one after the other.
    std::vector<std::string> rows;
    for (const ParamRow* row : ParamsIn(section)) rows.emplace_back(ParamName(*row));
    if (rows.empty()) continue;
    const auto first = std::find(keys.begin(), keys.end(), rows.front());
    ASSERT_NE(first, keys.end()) << section;
    ASSERT_LE(rows.size(), static_cast<std::size_t>(keys.end() - first)) << section;
    EXPECT_TRUE(std::equal(rows.begin(), rows.end(), first)) << "[" << section << "]'s rows out of the table's order";
  }
}

// The loader's error for a bad value names the row's key (with the link's index for a mass).
TEST(ParamsTest, EveryLoaderErrorNamesTheRowsKey) {
  for (const ParamRow& row : ParamTable()) {
    std::string bad = "\"abc\"", field(row.key);
    if (row.type == ParamType::kChoice) bad = "\"nonsense\"";
    if (row.type == ParamType::kLimits) bad = "[1.0, -1.0]";
    if (row.type == ParamType::kMasses) {
      bad = row.scope == ParamScope::kSerial ? "[0.1, -1.0]" : "[0.1, 0.1, 0.1, -1.0]";
      field += row.scope == ParamScope::kSerial ? "[1]" : "[3]";
    }
    const std::string toml = "[" + Section(row) + "]\n" + std::string(ParamName(row)) + " = " + bad + "\n";
    SceneResult r = ParseScene(toml, "bad.toml");
    ASSERT_TRUE(std::holds_alternative<ParseError>(r)) << toml;
    EXPECT_EQ(std::get<ParseError>(r).field, field) << std::get<ParseError>(r).ToString();
  }
}

// The checks below scenes/ name a parameter by its id; each row is the one row of its id (and link or joint)
// for each linkage it belongs to, so that a fault leads to one key.
TEST(ParamsTest, EveryRowIsTheRowOfItsId) {
  using engine::MechanismKind;
  for (const ParamRow& row : ParamTable()) {
    for (MechanismKind k : {MechanismKind::kSerial, MechanismKind::kFiveBar}) {
      const bool own =
          row.scope == ParamScope::kBoth || (row.scope == ParamScope::kSerial) == (k == MechanismKind::kSerial);
      if (own) {
        EXPECT_EQ(RowOf(row.id, row.id_index, k), &row) << row.key;
      }
    }
    if (row.scope == ParamScope::kBoth) {
      EXPECT_EQ(KeyOf(row.id), row.key);
    }
  }
  EXPECT_EQ(RowOf(mechanisms::ParamId::kLength, 4, MechanismKind::kSerial), nullptr);
  EXPECT_EQ(KeyOf(mechanisms::ParamId::kDt), "simulation.dt");
}

// What engine::Validate and the mechanisms' Validate say about a spoiled row starts with the row's key.
TEST(ParamsTest, EveryValidatorMessageNamesAKeyOfTheTable) {
  auto first_word = [](const std::string& e) {
    std::string w = e.substr(0, e.find(' '));
    if (!w.empty() && w.back() == ',') w.pop_back();
    return w;
  };
  // A fault as the table says it, with the scene's key ("" when valid).
  const auto said = [](const SimulationParams& q) {
    const auto e = engine::Validate(q);
    return e ? FaultText(*e, engine::Kind(q)) : std::string();
  };
  auto names_key = [&](const std::string& e, const std::string& field) {
    EXPECT_EQ(first_word(e), field) << e;
    const auto ref = ParseParamKey(first_word(e));
    EXPECT_TRUE(ref.has_value()) << e << ": no key of the table";
  };
  int spoiled = 0;
  for (const ParamRow& row : ParamTable()) {
    for (int i = 0; i < ParamCount(row); ++i) {
      SimulationParams p = ParamsOf(row);
      std::string field(row.key);
      switch (row.type) {
        case ParamType::kNumber:
          NumberOf(row, p) = NAN;
          break;
        case ParamType::kMasses:
          NumberOf(row, p, i) = 0;
          field += "[" + std::to_string(i) + "]";
          break;
        case ParamType::kLimits:
          LimitOf(row, p) = {true, 1.0, -1.0};
          break;
        case ParamType::kChoice:
          row.set_choice(p, 7);  // no such enumerator
          break;
      }
      const std::string e = said(p);
      ASSERT_FALSE(e.empty()) << field;
      names_key(e, field);
      ++spoiled;
    }
  }
  EXPECT_EQ(spoiled, static_cast<int>(ParamTable().size()) + 1 + 3);  // the masses rows: 2 and 4 links
  // The dynamic behaviour's stability checks and the cross-field ones.
  for (auto kind : {engine::MechanismKind::kSerial, engine::MechanismKind::kFiveBar}) {
    const std::string mech = kind == engine::MechanismKind::kSerial ? "serial" : "fivebar";
    SimulationParams p;
    p.linkage = mechanisms::DefaultLinkage(kind);
    p.behaviour = engine::Behaviour::kDynamic;
    p.physics.joint_damping = 0.5;
    names_key(said(p), mech + ".joint_damping");
    p.physics.joint_damping = 0.002;
    p.coupler.stiffness = 1e5;
    const std::string e = said(p);
    names_key(e, "simulation.coupler.stiffness");
    EXPECT_NE(e.find("the coupler's damping"), std::string::npos) << e;
  }
  SimulationParams order;
  order.friction.f2 = 0.9;
  names_key(said(order), "simulation.friction.f2");
  SimulationParams far;
  far.linkage = mechanisms::DefaultLinkage(engine::MechanismKind::kFiveBar);
  std::get<mechanisms::FiveBar>(far.linkage).l0 = 5;
  names_key(said(far), "fivebar.l0");
  // The two messages about a study case's own keys (not parameters) name the scene's case keys.
  const auto case_keys = SceneKeys("case");
  SimulationParams obstacle;
  obstacle.obstacles.count = 1;
  obstacle.obstacles.discs[0].radius = -1;
  EXPECT_EQ(said(obstacle).rfind("case.obstacles[0].radius ", 0), 0u);
  // (No message about case.mechanism: the linkage variant cannot hold a mechanism other than the two.)
  EXPECT_NE(std::find(case_keys.begin(), case_keys.end(), "obstacles"), case_keys.end());
}

// scenes/README.md documents every row, with the row's unit in the unit column.
TEST(ParamsTest, ReadmeDocumentsEveryRowWithItsUnit) {
  const std::string readme = test::ReadFile(std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/README.md");
  // Rows look like: | `serial.l1` | 0.20 | m | ... |
  const std::regex line(R"(\|\s*`([a-z_.0-9]+)`\s*\|[^|]*\|\s*([^|]*?)\s*\|)");
  std::map<std::string, std::string> unit;
  for (std::sregex_iterator it(readme.begin(), readme.end(), line), end; it != end; ++it) {
    unit[(*it)[1].str()] = (*it)[2].str();
  }
  for (const ParamRow& row : ParamTable()) {
    ASSERT_TRUE(unit.count(std::string(row.key))) << row.key << " is not in scenes/README.md's key tables";
    EXPECT_EQ(unit[std::string(row.key)], row.unit) << row.key;
  }
}

TEST(ParamsTest, TextAndKeysAsAScriptWritesThem) {
  SimulationParams p;
  const ParamRow& lim = *FindParam("serial.theta1_limits");
  EXPECT_FALSE(SetFromText(lim, -1, p, "[-1.5,1]").has_value());
  EXPECT_TRUE(std::get<mechanisms::SerialArm>(p.linkage).limits[0].enabled);
  EXPECT_EQ(std::get<mechanisms::SerialArm>(p.linkage).limits[0].min, -1.5);
  EXPECT_FALSE(SetFromText(lim, -1, p, "off").has_value());
  EXPECT_FALSE(std::get<mechanisms::SerialArm>(p.linkage).limits[0].enabled);
  EXPECT_EQ(SetFromText(lim, -1, p, "1").value_or(""), "serial.theta1_limits: expected MIN,MAX [rad] or off, got '1'");
  const auto mass = ParseParamKey("fivebar.masses[2]");
  ASSERT_TRUE(mass.has_value());
  EXPECT_EQ(mass->index, 2);
  EXPECT_FALSE(SetFromText(*mass->row, mass->index, p, "0.3").has_value());
  EXPECT_EQ(p.physics.mass[2], 0.3);
  EXPECT_FALSE(ParseParamKey("fivebar.masses[4]").has_value());
  EXPECT_FALSE(ParseParamKey("serial.l1[0]").has_value());
  EXPECT_FALSE(ParseParamKey("serial.K").has_value());
  EXPECT_EQ(SetFromText(*FindParam("simulation.behaviour"), -1, p, "fast").value_or(""),
            "simulation.behaviour: expected kinematic or dynamic, got 'fast'");
  // The names before the table are no keys; each is refused naming the key that replaced it.
  EXPECT_EQ(RenamedKeyError("fivebar.K").value_or(""),
            "'fivebar.K' is no longer a key: use 'simulation.coupler.stiffness VALUE fivebar'");
  EXPECT_EQ(RenamedKeyError("fivebar.limit1_deg").value_or(""),
            "'fivebar.limit1_deg' is no longer a key: use 'fivebar.theta1_limits VALUE_IN_RADIANS'");
  EXPECT_FALSE(RenamedKeyError("serial.l1").has_value());
  for (const char* old : {"serial.K", "serial.B", "serial.c", "serial.f1", "serial.f2", "serial.rendering",
                          "serial.behaviour", "serial.limit1_deg", "serial.limit2_deg", "serial.margin_deg"}) {
    EXPECT_FALSE(ParseParamKey(old).has_value()) << old;
    const std::string e = RenamedKeyError(old).value_or("");
    const std::string key = e.substr(e.find("use '") + 5, e.find(' ', e.find("use '") + 5) - e.find("use '") - 5);
    EXPECT_NE(FindParam(key), nullptr) << e;
  }
}

}  // namespace
}  // namespace kinhaptics::scenes
