// Tests cli/src/cli_params.cpp through the headless binary: every flag that sets a parameter of a linkage's
// simulation reads it through the parameter table, so a bad value gives one line, exit 2, naming the flag,
// the table's key (a key FindParam knows) and its unit, with the value as typed; --help says which key each
// flag sets; good values still run.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <ostream>
#include <string>

#include "kinhaptics/scenes/params.h"
#include "test_util.h"

namespace {

// The scenes tests' runner: stderr only when its second argument is true, else stdout.
using Result = kinhaptics::test::Process;
using kinhaptics::test::RunHeadless;

struct BadFlag {
  const char* name;  // the test's name
  const char* args;
  const char* line;  // the whole expected line, after "kinhaptics: "
  const char* key;   // the table's key it names
};

// Printed as its arguments (ctest's test names carry the parameter's print, which must not change per run).
void PrintTo(const BadFlag& b, std::ostream* os) { *os << b.args; }

class BadParamFlagTest : public ::testing::TestWithParam<BadFlag> {};

TEST_P(BadParamFlagTest, GivesOneLineNamingTheKeyAndUnit) {
  const BadFlag& b = GetParam();
  const Result r = RunHeadless(b.args, true);
  EXPECT_EQ(r.exit_code, 2) << b.args << "\n" << r.out;
  EXPECT_EQ(r.out, std::string("kinhaptics: ") + b.line + "\n") << b.args;
  EXPECT_NE(kinhaptics::scenes::FindParam(b.key), nullptr) << b.key << " is not a key of the parameter table";
  EXPECT_NE(r.out.find(b.key), std::string::npos) << r.out;
}

INSTANTIATE_TEST_SUITE_P(
    Flags, BadParamFlagTest,
    ::testing::Values(
        BadFlag{"KinematicsSerialLengthNotANumber", "kinematics serial --lengths 0.2,abc --ik 0.1,0.1",
                "--lengths: serial.l2: expected a number [m] ('abc' is not a number)", "serial.l2"},
        BadFlag{"KinematicsFiveBarTooFewLengths", "kinematics fivebar --lengths 0.1,0.12 --ik 0,0",
                "--lengths: expected 5 comma-separated values (fivebar.l0, fivebar.l1, fivebar.l2, fivebar.l3, "
                "fivebar.l4 [m]), got 2 in '0.1,0.12'",
                "fivebar.l4"},
        BadFlag{"KinematicsNegativeLength", "kinematics serial --lengths -0.2,0.15 --ik 0.1,0.1",
                "serial.l1 must be > 0 and at most 10 [m], got -0.2", "serial.l1"},
        BadFlag{"MapSerialLimitNotANumber",
                "map serial --lengths 0.2,0.15 --joint-limits 1,q --layer index --size 32 --out x.png",
                "--joint-limits: serial.theta1_limits: expected MIN,MAX [rad] ('q' is not a number)",
                "serial.theta1_limits"},
        BadFlag{"MapFiveBarSecondLimitNotANumber",
                "map fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --joint-limits 0,3,0,x --layer index --size 32 "
                "--out x.png",
                "--joint-limits: fivebar.theta2_limits: expected MIN,MAX [rad] ('x' is not a number)",
                "fivebar.theta2_limits"},
        BadFlag{"MapLimitsOddCount",
                "map serial --lengths 0.2,0.15 --joint-limits 1,0,3 --layer index --size 32 --out x.png",
                "--joint-limits: expected 2 or 4 comma-separated values (serial.theta1_limits, "
                "serial.theta2_limits [rad]), got 3 in '1,0,3'",
                "serial.theta2_limits"},
        BadFlag{"MapMarginNotANumber", "map serial --lengths 0.2,0.15 --margin abc --layer index --size 32 --out x.png",
                "--margin: serial.limit_margin: expected a number [rad] ('abc' is not a number)",
                "serial.limit_margin"},
        BadFlag{"MapFiveBarMarginZero",
                "map fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --margin 0 --layer index --size 32 --out x.png",
                "fivebar.limit_margin must be > 0 and finite [rad], got 0", "fivebar.limit_margin"},
        BadFlag{"RunBehaviourUnknown", "run scenes/default.toml --behaviour fast",
                "--behaviour: simulation.behaviour: expected \"kinematic\" or \"dynamic\" (got 'fast') (see --help)",
                "simulation.behaviour"},
        BadFlag{"PlotFrictionCTooLarge", "plot friction --c 1e400 --out x.png",
                "--c: simulation.friction.c: expected a number [N] ('1e400' is too large for a double (at most about "
                "1.8e308))",
                "simulation.friction.c"},
        BadFlag{"PlotFrictionF1NotANumber", "plot friction --f1 x --out x.png",
                "--f1: simulation.friction.f1: expected a number [-] ('x' is not a number)", "simulation.friction.f1"},
        BadFlag{"PlotFrictionF2AboveF1", "plot friction --f1 0.2 --f2 0.5 --out x.png",
                "--c/--f1/--f2: simulation.friction.f2 needs 0 <= f2 < f1 <= 1, got f1 0.2 and f2 0.5",
                "simulation.friction.f2"},
        BadFlag{"PlotAssemblyEmptyLength", "plot assembly --lengths 0.1,0.12,,0.16,0.16 --out x.png",
                "--lengths: fivebar.l2: expected a number [m] ('' is not a number)", "fivebar.l2"},
        // plot limit-index draws the serial arm's joint 1: its stops are that row's, said as map says them.
        BadFlag{"PlotLimitIndexNotANumber", "plot limit-index --joint-limits -1,q --out x.png",
                "--joint-limits: serial.theta1_limits: expected MIN,MAX [rad] ('q' is not a number)",
                "serial.theta1_limits"},
        BadFlag{"PlotLimitIndexFourValues", "plot limit-index --joint-limits -1,1,-2,2 --out x.png",
                "--joint-limits: expected 2 comma-separated values (serial.theta1_limits [rad]), got 4 in '-1,1,-2,2'",
                "serial.theta1_limits"},
        BadFlag{"PlotLimitIndexMinAboveMax", "plot limit-index --joint-limits 1,0 --out x.png",
                "serial.theta1_limits needs min < max, got min 1 and max 0", "serial.theta1_limits"},
        BadFlag{"MapLimitMinAboveMax",
                "map serial --lengths 0.2,0.15 --joint-limits 1,0 --layer index --size 32 --out x.png",
                "serial.theta1_limits needs min < max, got min 1 and max 0", "serial.theta1_limits"}),
    [](const ::testing::TestParamInfo<BadFlag>& p) { return std::string(p.param.name); });

// --help names the key each parameter flag sets.
TEST(CliParamsTest, HelpSaysWhichKeyEachFlagSets) {
  struct Help {
    const char* args;
    const char* text;
  };
  for (const Help& h :
       {Help{"kinematics serial --help", "(sets serial.l1, serial.l2 [m])"},
        Help{"kinematics fivebar --help", "(sets fivebar.l0, fivebar.l1, fivebar.l2, fivebar.l3, fivebar.l4 [m])"},
        Help{"map serial --help", "(sets serial.theta1_limits, serial.theta2_limits [rad])"},
        Help{"map fivebar --help", "(sets fivebar.limit_margin [rad])"},
        Help{"run --help", "(sets simulation.behaviour)"},
        Help{"plot friction --help", "(sets simulation.friction.c [N])"},
        Help{"plot friction --help", "(sets simulation.friction.f2 [-])"},
        Help{"plot assembly --help", "(sets fivebar.l0, fivebar.l1"},
        Help{"plot limit-index --help", "MIN,MAX [rad] (sets serial.theta1_limits [rad])"}}) {
    const Result r = RunHeadless(h.args, false);
    EXPECT_EQ(r.exit_code, 0) << h.args;
    EXPECT_NE(r.out.find(h.text), std::string::npos) << h.args << " lacks " << h.text << "\n" << r.out;
  }
}

// The values the table reads reach the run: the behaviour shows in the summary, the lengths in the solution.
TEST(CliParamsTest, GoodValuesStillRun) {
  const Result dyn = RunHeadless("run scenes/default.toml --behaviour dynamic --quiet --json -", false);
  EXPECT_EQ(dyn.exit_code, 0) << dyn.out;
  EXPECT_NE(dyn.out.find("\"behaviour\":\"dynamic\""), std::string::npos) << dyn.out;
  const Result kin = RunHeadless("run scenes/default.toml --behaviour kinematic --quiet --json -", false);
  EXPECT_EQ(kin.exit_code, 0) << kin.out;
  EXPECT_NE(kin.out.find("\"behaviour\":\"kinematic\""), std::string::npos) << kin.out;
  // theta1 = 0, theta2 = 0: E at (L1 + L2, 0).
  const Result dk = RunHeadless("kinematics serial --lengths 0.25,0.125 --dk 0,0", false);
  EXPECT_EQ(dk.exit_code, 0) << dk.out;
  EXPECT_NE(dk.out.find("[0.375,0.0]"), std::string::npos) << dk.out;
}

}  // namespace
