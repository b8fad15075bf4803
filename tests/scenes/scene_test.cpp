// Tests scenes/src/scene.cpp: the TOML scene format, its defaults, overrides and one-line errors.
#include "kinhaptics/scenes/scene.h"

#include <gtest/gtest.h>

#include <map>
#include <regex>

#include "test_util.h"

namespace kinhaptics::scenes {
namespace {

Scene ParseOk(const std::string& text) {
  SceneResult r = ParseScene(text, "test.toml");
  if (auto* e = std::get_if<ParseError>(&r)) {
    ADD_FAILURE() << e->ToString();
    return {};
  }
  return std::get<Scene>(std::move(r));
}

ParseError ParseBad(const std::string& text) {
  SceneResult r = ParseScene(text, "bad.toml");
  if (std::holds_alternative<Scene>(r)) {
    ADD_FAILURE() << "expected an error for:\n" << text;
    return {};
  }
  return std::get<ParseError>(r);
}

TEST(SceneTest, EmptyFileGivesTheEngineDefaultsAndNoCases) {
  const Scene s = ParseOk("");
  const engine::SimulationParams d;
  EXPECT_EQ(kinhaptics::engine::Kind(s.serial.params), engine::MechanismKind::kSerial);
  EXPECT_EQ(kinhaptics::engine::Kind(s.fivebar.params), engine::MechanismKind::kFiveBar);
  EXPECT_EQ(std::get<kinhaptics::mechanisms::SerialArm>(s.serial.params.linkage).l1,
            std::get<kinhaptics::mechanisms::SerialArm>(d.linkage).l1);
  EXPECT_EQ(std::get<kinhaptics::mechanisms::FiveBar>(s.fivebar.params.linkage).l3,
            kinhaptics::mechanisms::FiveBar{}.l3);
  EXPECT_EQ(s.serial.params.coupler.stiffness, d.coupler.stiffness);
  EXPECT_EQ(s.serial.params.friction.f1, d.friction.f1);
  EXPECT_EQ(s.serial.params.behaviour, engine::Behaviour::kKinematic);
  EXPECT_EQ(s.serial.params.rendering, mechanisms::RenderingMode::kComposed);
  EXPECT_FALSE(std::get<kinhaptics::mechanisms::SerialArm>(s.serial.params.linkage).limits[0].enabled);
  EXPECT_TRUE(s.cases.empty());
}

// Every key the parser accepts is documented in scenes/README.md as `section.key`, with its default.
TEST(SceneTest, EveryKeyIsDocumentedInTheReadme) {
  const std::string readme = test::ReadFile(std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/README.md");
  ASSERT_FALSE(readme.empty());
  for (const std::string section : {"scene", "simulation", "simulation.coupler", "simulation.friction", "serial",
                                    "fivebar", "runner", "case", "case.obstacles", "case.mode_change", "case.hand"}) {
    for (const auto& key : SceneKeys(section)) {
      const std::string name = "`" + section + "." + key + "`";
      EXPECT_NE(readme.find(name), std::string::npos) << name << " is not documented in scenes/README.md";
    }
  }
}

// An unknown key's error lists the section's keys, the table's parameters among the section's own keys in
// the order they always had.
TEST(SceneTest, UnknownKeyListsTheSectionsKeysInOrder) {
  struct Want {
    const char* toml;
    const char* message;
  };
  for (const Want& w : {
           Want{"nonsense = 1\n", "unknown key; known keys here: scene simulation serial fivebar runner case"},
           Want{"[simulation]\nnonsense = 1\n",
                "unknown key; known keys here: behaviour rendering dt friction_stiffness coupler friction"},
           Want{"[simulation.friction]\nnonsense = 1\n", "unknown key; known keys here: c f1 f2"},
           Want{"[serial]\nnonsense = 1\n",
                "unknown key; known keys here: l1 l2 theta1_limits theta2_limits limit_margin masses joint_damping "
                "joint_friction posture"},
           Want{"[fivebar]\nnonsense = 1\n",
                "unknown key; known keys here: l0 l1 l2 l3 l4 theta1_limits theta2_limits limit_margin masses "
                "joint_damping joint_friction working_mode assembly_mode"},
           Want{"[runner]\nnonsense = 1\n", "unknown key; known keys here: speed timeout catch_radius"},
       }) {
    const ParseError e = ParseBad(w.toml);
    EXPECT_EQ(e.message, w.message) << w.toml;
    EXPECT_EQ(e.got, "nonsense") << w.toml;
  }
}

// A name the GUI's scripts took before the parameter table, written in a scene: refused naming its key.
TEST(SceneTest, RenamedKeyNamesTheKeyThatReplacedIt) {
  const ParseError e = ParseBad("[fivebar]\nl0 = 0.1\nmargin_deg = 10\n");
  EXPECT_EQ(e.field, "fivebar.margin_deg");
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.message, "'fivebar.margin_deg' is no longer a key: use 'fivebar.limit_margin VALUE_IN_RADIANS'");
}

// The README's default column agrees with what an empty file gives, for every numeric scalar.
TEST(SceneTest, ReadmeDefaultsMatchTheParser) {
  const std::string readme = test::ReadFile(std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/README.md");
  const Scene s = ParseOk("[[case]]\nname = \"c\"\nmechanism = \"serial\"\norigin = [0.25, 0]\ntarget = [0.2, 0.1]\n");
  const auto& sp = s.serial.params;
  const auto& fp = s.fivebar.params;
  const std::map<std::string, double> parsed{
      {"simulation.dt", sp.dt},
      {"simulation.friction_stiffness", sp.friction_stiffness},
      {"simulation.coupler.stiffness", sp.coupler.stiffness},
      {"simulation.coupler.damping", sp.coupler.damping},
      {"simulation.friction.c", sp.friction.c},
      {"simulation.friction.f1", sp.friction.f1},
      {"simulation.friction.f2", sp.friction.f2},
      {"serial.l1", std::get<kinhaptics::mechanisms::SerialArm>(sp.linkage).l1},
      {"serial.l2", std::get<kinhaptics::mechanisms::SerialArm>(sp.linkage).l2},
      {"serial.limit_margin", std::get<kinhaptics::mechanisms::SerialArm>(sp.linkage).limit_margin},
      {"serial.joint_damping", sp.physics.joint_damping},
      {"serial.joint_friction", sp.physics.joint_friction},
      {"serial.posture", s.serial.initial_mode.posture},
      {"fivebar.l0", std::get<kinhaptics::mechanisms::FiveBar>(fp.linkage).l0},
      {"fivebar.l1", std::get<kinhaptics::mechanisms::FiveBar>(fp.linkage).l1},
      {"fivebar.l2", std::get<kinhaptics::mechanisms::FiveBar>(fp.linkage).l2},
      {"fivebar.l3", std::get<kinhaptics::mechanisms::FiveBar>(fp.linkage).l3},
      {"fivebar.l4", std::get<kinhaptics::mechanisms::FiveBar>(fp.linkage).l4},
      {"fivebar.limit_margin", std::get<kinhaptics::mechanisms::FiveBar>(fp.linkage).limit_margin},
      {"fivebar.joint_damping", fp.physics.joint_damping},
      {"fivebar.joint_friction", fp.physics.joint_friction},
      {"fivebar.assembly_mode", s.fivebar.initial_mode.assembly},
      {"runner.speed", s.cases[0].speed},
      {"runner.timeout", s.cases[0].timeout},
      {"runner.catch_radius", s.cases[0].catch_radius},
  };
  // Rows look like: | `serial.l1` | 0.20 | m | ... |
  const std::regex row(R"(\|\s*`([a-z_.0-9]+)`\s*\|\s*([-+]?[0-9][0-9.eE+-]*)\s*\|)");
  std::map<std::string, double> documented;
  for (std::sregex_iterator it(readme.begin(), readme.end(), row), end; it != end; ++it) {
    documented[(*it)[1].str()] = std::stod((*it)[2].str());
  }
  for (const auto& [key, value] : parsed) {
    ASSERT_TRUE(documented.count(key)) << key << " has no numeric default in scenes/README.md";
    EXPECT_DOUBLE_EQ(documented[key], value) << key;
  }
}

TEST(SceneTest, EveryFieldIsReadWhenGiven) {
  const Scene s = ParseOk(R"(
[scene]
title = "T"
text = "hello"
[simulation]
behaviour = "dynamic"
rendering = "inside"
dt = 0.0005
friction_stiffness = 2500
coupler = { stiffness = 1500, damping = 1.0 }
friction = { c = 2.0, f1 = 0.6, f2 = 0.2 }
[serial]
l1 = 0.3
l2 = 0.2
theta1_limits = [-1.2, 1.2]
theta2_limits = [-3.0, 3.0]
limit_margin = 0.2
masses = [0.1, 0.2]
joint_damping = 0.01
joint_friction = 0.001
posture = -1
[fivebar]
l0 = 0.2
l1 = 0.15
l2 = 0.14
l3 = 0.2
l4 = 0.21
limit_margin = 0.1
masses = [0.1, 0.2, 0.3, 0.4]
working_mode = [1, -1]
assembly_mode = -1
[runner]
speed = 0.1
timeout = 5
catch_radius = 0.02
[[case]]
name = "a"
mechanism = "serial"
origin = [0.3, 0.1]
target = [0.25, 0.2]
waypoints = [[0.3, 0.15]]
obstacles = [{ center = [0.0, 0.3], radius = 0.05 }]
text = "go"
claim = "smooth"
posture = 1
speed = 0.02
timeout = 7
catch_radius = 0.005
mode_change = { after_waypoint = 1, posture = -1 }
)");
  EXPECT_EQ(s.title, "T");
  EXPECT_EQ(s.text, "hello");
  const auto& p = s.serial.params;
  EXPECT_EQ(p.behaviour, engine::Behaviour::kDynamic);
  EXPECT_EQ(p.rendering, mechanisms::RenderingMode::kInside);
  EXPECT_EQ(p.dt, 0.0005);
  EXPECT_EQ(p.friction_stiffness, 2500);
  EXPECT_EQ(p.coupler.stiffness, 1500);
  EXPECT_EQ(p.coupler.damping, 1.0);
  EXPECT_EQ(p.friction.c, 2.0);
  EXPECT_EQ(p.friction.f1, 0.6);
  EXPECT_EQ(p.friction.f2, 0.2);
  EXPECT_EQ(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).l1, 0.3);
  EXPECT_TRUE(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limits[0].enabled);
  EXPECT_EQ(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limits[1].min, -3.0);
  EXPECT_EQ(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limit_margin, 0.2);
  EXPECT_EQ(p.physics.mass[1], 0.2);
  EXPECT_EQ(p.physics.joint_damping, 0.01);
  EXPECT_EQ(p.physics.joint_friction, 0.001);
  EXPECT_EQ(s.serial.initial_mode.posture, -1);
  const auto& f = s.fivebar.params;
  EXPECT_EQ(f.behaviour, engine::Behaviour::kDynamic);  // [simulation] applies to both mechanisms
  EXPECT_EQ(std::get<kinhaptics::mechanisms::FiveBar>(f.linkage).l0, 0.2);
  EXPECT_EQ(std::get<kinhaptics::mechanisms::FiveBar>(f.linkage).l4, 0.21);
  EXPECT_EQ(f.physics.mass[3], 0.4);
  EXPECT_EQ(s.fivebar.initial_mode.working, (mechanisms::WorkingMode{1, -1}));
  EXPECT_EQ(s.fivebar.initial_mode.assembly, -1);
  ASSERT_EQ(s.cases.size(), 1u);
  const StudyCase& c = s.cases[0];
  EXPECT_EQ(c.name, "a");
  EXPECT_EQ(c.claim, 1);
  EXPECT_EQ(c.start_mode.posture, 1);  // the case overrides the mechanism's posture
  EXPECT_EQ(c.speed, 0.02);
  EXPECT_EQ(c.timeout, 7);
  EXPECT_EQ(c.catch_radius, 0.005);
  ASSERT_EQ(c.waypoints.size(), 1u);
  ASSERT_EQ(c.obstacles.size(), 1u);
  EXPECT_EQ(c.obstacles[0].radius, 0.05);
  ASSERT_TRUE(c.mode_change.has_value());
  EXPECT_EQ(c.mode_change->after_waypoint, 1);
  EXPECT_EQ(c.mode_change->mode.posture, -1);
}

TEST(SceneTest, CaseDefaultsComeFromTheRunnerTable) {
  const Scene s = ParseOk(
      "[runner]\nspeed = 0.03\n[[case]]\nname = \"c\"\nmechanism = \"fivebar\"\norigin = [0.05, 0.18]\n"
      "target = [0.1, 0.2]\n");
  EXPECT_EQ(s.cases[0].speed, 0.03);
  EXPECT_EQ(s.cases[0].start_mode, s.fivebar.initial_mode);
  EXPECT_EQ(s.FindCase("c", engine::MechanismKind::kFiveBar), &s.cases[0]);
  EXPECT_EQ(s.FindCase("c", engine::MechanismKind::kSerial), nullptr);
}

struct BadCase {
  const char* what;
  const char* text;
  const char* position;  // "LINE:COL"
  const char* field;
};

class SceneErrorTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(SceneErrorTest, NamesFileLineColumnAndField) {
  const BadCase& b = GetParam();
  const ParseError e = ParseBad(b.text);
  EXPECT_EQ(std::to_string(e.line) + ":" + std::to_string(e.column), b.position) << e.ToString();
  EXPECT_EQ(e.field, b.field) << e.ToString();
  const std::string line = e.ToString();
  EXPECT_EQ(line.rfind(std::string("bad.toml:") + b.position + ": " + b.field + ": ", 0), 0u) << line;
  EXPECT_EQ(line.find('\n'), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    Malformed, SceneErrorTest,
    ::testing::Values(
        BadCase{"unknown top-level table", "[serail]\nl1 = 0.2\n", "1:2", "serail"},
        BadCase{"unknown key in a sub-table", "[simulation]\ncoupler = { stiffness = 1, dampin = 2 }\n", "2:28",
                "simulation.coupler.dampin"},
        BadCase{"unknown key in a case",
                "[[case]]\nname='a'\nmechanism='serial'\norigin=[0.25,0]\ntarget=[0.2,0.1]\n"
                "colour='red'\n",
                "6:1", "case[0].colour"},
        BadCase{"zero length", "[serial]\nl2 = 0\n", "2:6", "serial.l2"},
        BadCase{"integer posture out of range", "[serial]\nposture = 2\n", "2:11", "serial.posture"},
        BadCase{"limits reversed", "[serial]\ntheta1_limits = [1.0, -1.0]\n", "2:17", "serial.theta1_limits"},
        BadCase{"wrong number of masses", "[fivebar]\nmasses = [0.1, 0.1]\n", "2:10", "fivebar.masses"},
        BadCase{"negative mass", "[serial]\nmasses = [0.1, -0.1]\n", "2:16", "serial.masses[1]"},
        BadCase{"f1 above 1", "[simulation.friction]\nf1 = 1.5\n", "2:6", "simulation.friction.f1"},
        BadCase{"bad behaviour", "[simulation]\nbehaviour = 'fast'\n", "2:13", "simulation.behaviour"},
        BadCase{"dt too large", "[simulation]\ndt = 0.1\n", "2:6", "simulation.dt"},
        BadCase{"serial key on a five-bar case",
                "[[case]]\nname='a'\nmechanism='fivebar'\norigin=[0.05,0.18]\ntarget=[0.1,0.2]\nposture=1\n", "6:9",
                "case[0].posture"},
        BadCase{"obstacle covering the origin",
                "[[case]]\nname='a'\nmechanism='serial'\norigin=[0.25,0]\ntarget=[0.2,0.1]\n"
                "obstacles=[{center=[0.25,0.0], radius=0.01}]\n",
                "6:12", "case[0].obstacles[0]"},
        BadCase{"duplicate case name",
                "[[case]]\nname='a'\nmechanism='serial'\norigin=[0.25,0]\ntarget=[0.2,0.1]\n"
                "[[case]]\nname='a'\nmechanism='serial'\norigin=[0.25,0]\ntarget=[0.2,0.1]\n",
                "7:6", "case[1].name"},
        BadCase{"origin beyond a joint limit in the start mode",
                "[serial]\ntheta1_limits=[-0.1, 0.1]\n[[case]]\nname='a'\nmechanism='serial'\norigin=[0.0,0.25]\n"
                "target=[0.3,0.0]\n",
                "6:8", "case[0].origin"},
        BadCase{"mode change after a waypoint that does not exist",
                "[[case]]\nname='a'\nmechanism='serial'\norigin=[0.25,0]\ntarget=[0.2,0.1]\n"
                "mode_change={after_waypoint=2, posture=-1}\n",
                "6:29", "case[0].mode_change.after_waypoint"},
        BadCase{"case is not an array of tables", "case = 3\n", "1:8", "case"},
        BadCase{"a time-out whose tick count would overflow", "[runner]\ntimeout = 1e7\n", "2:11", "runner.timeout"},
        BadCase{"one speed for two segments",
                "[[case]]\nname='a'\nmechanism='serial'\norigin=[0.25,0]\ntarget=[0.2,0.1]\nwaypoints=[[0.25,0.1]]\n"
                "speeds=[0.1]\n",
                "7:8", "case[0].speeds"},
        BadCase{"a zero segment speed",
                "[[case]]\nname='a'\nmechanism='serial'\norigin=[0.25,0]\ntarget=[0.2,0.1]\nspeeds=[0.0]\n", "6:9",
                "case[0].speeds[0]"},
        BadCase{"a segment speed faster than the hand's bound",
                "[[case]]\nname='a'\nmechanism='serial'\norigin=[0.25,0]\ntarget=[0.2,0.1]\nspeeds=[11.0]\n", "6:9",
                "case[0].speeds[0]"},
        BadCase{"segment speeds too slow for their path",
                "[[case]]\nname='a'\nmechanism='serial'\norigin=[0.25,0]\ntarget=[0.2,0.1]\n"
                "waypoints=[[0.2,0.1],[0.25,0],[0.2,0.1],[0.25,0]]\nspeeds=[1.0, 1e-4, 1e-4, 1e-4, 1e-4]\n",
                "7:8", "case[0].speeds"},
        BadCase{"unknown key of the hand",
                "[[case]]\nname='a'\nmechanism='serial'\norigin=[0.25,0]\ntarget=[0.2,0.1]\nhand={stifness=1}\n", "6:7",
                "case[0].hand.stifness"},
        BadCase{"a negative hand stiffness",
                "[[case]]\nname='a'\nmechanism='serial'\norigin=[0.25,0]\ntarget=[0.2,0.1]\nhand={stiffness=-1}\n",
                "6:17", "case[0].hand.stiffness"},
        BadCase{"unterminated string", "[scene]\ntitle = \"abc\n", "2:13", "syntax"},
        // Stability is checked for both mechanisms, in the dynamic behaviour too, at the scene's own key.
        BadCase{"a hand too slow for its path",
                "[[case]]\nname='a'\nmechanism='serial'\norigin=[0.25,0]\ntarget=[0.2,0.1]\nspeed=1e-4\n"
                "waypoints=[[0.2,0.1],[0.25,0],[0.2,0.1],[0.25,0]]\n",
                "6:7", "case[0].speed"},
        BadCase{"a hand slower than 0.1 mm/s", "[runner]\nspeed = 1e-300\n", "2:9", "runner.speed"},
        BadCase{"unstable serial joint damping", "[serial]\njoint_damping = 100.0\n", "2:17", "serial.joint_damping"},
        BadCase{"unstable five-bar joint damping", "[fivebar]\njoint_damping = 100.0\n", "2:17",
                "fivebar.joint_damping"},
        BadCase{"masses too light for the default damping", "[serial]\nmasses = [1e-9, 0.1]\n", "1:1",
                "serial.joint_damping"},
        BadCase{"unstable dynamic coupler",
                "[simulation]\nbehaviour = 'dynamic'\ncoupler = { stiffness = 1e12, damping = 2.0 }\n", "3:25",
                "simulation.coupler.stiffness"}));

// A coupler too stiff for the dynamic behaviour is the scene's error only when the scene is dynamic; the
// switch to dynamic refuses it on its own (engine::Validate in the GUI and the runner).
TEST(SceneTest, AStiffCouplerIsAllowedInAKinematicScene) {
  const SceneResult r =
      ParseScene("[simulation]\nbehaviour = 'kinematic'\ncoupler = { stiffness = 1e6, damping = 2.0 }\n", "k.toml");
  EXPECT_TRUE(std::holds_alternative<Scene>(r)) << std::get<ParseError>(r).ToString();
}

TEST(SceneTest, AnUnstableJointDampingNamesTheSceneKeyAndTheBound) {
  const std::string e = ParseBad("[fivebar]\njoint_damping = 100.0\n").ToString();
  EXPECT_NE(e.find("fivebar.joint_damping: 100 N*m*s/rad is unstable on these links at dt 0.001 s: at most"),
            std::string::npos)
      << e;
  EXPECT_EQ(e.find("physics."), std::string::npos) << e;  // the engine's struct name is no scene key
  const std::string c =
      ParseBad("[simulation]\nbehaviour = 'dynamic'\ncoupler = { stiffness = 1e12, damping = 2.0 }\n").ToString();
  EXPECT_NE(c.find("with the coupler's damping 2 N*s/m is unstable"), std::string::npos) << c;
}

TEST(SceneTest, LoadSceneRefusesSpecialFilesAndReadsABomAndCrlf) {
  for (const char* dev : {"/dev/zero", "/dev/urandom", "/dev/full"}) {
    SceneResult r = LoadScene(dev);
    ASSERT_TRUE(std::holds_alternative<ParseError>(r)) << dev;
    EXPECT_EQ(std::get<ParseError>(r).ToString(),
              std::string(dev) + ":0:0: file: is a character device, not a scene file");
  }
  const test::TempPath file("bom.toml");
  test::WriteFile(file.str(), "\xEF\xBB\xBF[scene]\r\ntitle = \"bom\"\r\n[serial]\r\nl1 = 0.21\r\n");
  SceneResult r = LoadScene(file.str());
  ASSERT_TRUE(std::holds_alternative<Scene>(r)) << std::get<ParseError>(r).ToString();
  EXPECT_EQ(std::get<Scene>(r).title, "bom");
  EXPECT_EQ(std::get<kinhaptics::mechanisms::SerialArm>(std::get<Scene>(r).serial.params.linkage).l1, 0.21);
}

TEST(SceneTest, SegmentSpeedsAndTheHandAreRead) {
  const Scene s = ParseOk(
      "[[case]]\nname='a'\nmechanism='serial'\norigin=[0.25,0]\ntarget=[0.2,0.1]\nwaypoints=[[0.25,0.1]]\n"
      "speeds=[0.05, 0.6]\nhand={stiffness=1000, damping=20, max_lead=0.01, mass=0.2}\n"
      "[[case]]\nname='b'\nmechanism='serial'\norigin=[0.25,0]\ntarget=[0.2,0.1]\n");
  ASSERT_EQ(s.cases.size(), 2u);
  EXPECT_EQ(s.cases[0].segment_speeds, (std::vector<double>{0.05, 0.6}));
  EXPECT_EQ(s.cases[0].hand.stiffness, 1000);
  EXPECT_EQ(s.cases[0].hand.damping, 20);
  EXPECT_EQ(s.cases[0].hand.max_lead, 0.01);
  EXPECT_EQ(s.cases[0].hand.mass, 0.2);
  // Absent: one speed, and the scripted hand's own defaults.
  EXPECT_TRUE(s.cases[1].segment_speeds.empty());
  EXPECT_EQ(s.cases[1].hand.stiffness, 200);
  EXPECT_EQ(s.cases[1].hand.max_lead, 0.02);
}

TEST(SceneTest, LoadSceneReportsAMissingFileWithoutThrowing) {
  SceneResult r = LoadScene("/nonexistent/kinhaptics/scene.toml");
  ASSERT_TRUE(std::holds_alternative<ParseError>(r));
  EXPECT_EQ(std::get<ParseError>(r).ToString(),
            "/nonexistent/kinhaptics/scene.toml:0:0: file: cannot be opened: No such file or directory");
}

TEST(SceneTest, LoadSceneRefusesAFolder) {
  SceneResult r = LoadScene(KINHAPTICS_SCENES_TEST_DATA);
  ASSERT_TRUE(std::holds_alternative<ParseError>(r));
  EXPECT_NE(std::get<ParseError>(r).ToString().find("file: is a folder, not a scene file"), std::string::npos);
}

// The GUI keeps the scene it had: an error comes back instead of a scene, never a partly filled one.
TEST(SceneTest, AnErrorLeavesTheCallersSceneAsItWas) {
  Scene current = DefaultScene();
  const std::size_t cases = current.cases.size();
  SceneResult r = LoadScene(std::string(KINHAPTICS_SCENES_TEST_DATA) + "/negative_length.toml");
  if (auto* s = std::get_if<Scene>(&r)) current = *s;
  EXPECT_TRUE(std::holds_alternative<ParseError>(r));
  EXPECT_EQ(current.cases.size(), cases);
  EXPECT_EQ(current.path, "<default>");
}

}  // namespace
}  // namespace kinhaptics::scenes
