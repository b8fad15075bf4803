// Tests the `kinhaptics kinematics` verb (cli/src/cli_kinematics.cpp): its JSON and its exit codes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace {

struct Result {
  int exit_code = -1;
  std::string out;
};

// Runs the headless binary with args; stdout captured, stderr to a file read back as part of out on failure.
Result RunCli(const std::string& args, bool merge_stderr = false) {
  const std::string cmd = std::string(KINHAPTICS_HEADLESS) + " " + args + (merge_stderr ? " 2>&1" : " 2>/dev/null");
  Result r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe) != nullptr) r.out += buf.data();
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(CliKinematicsTest, SerialInverseGivesBothPosturesThatReachThePoint) {
  const Result r = RunCli("kinematics serial --lengths 0.2,0.15 --ik 0.2,0.1");
  ASSERT_EQ(r.exit_code, 0);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["mechanism"], "serial");
  ASSERT_EQ(j["solutions"].size(), 2u);
  EXPECT_EQ(j["solutions"][0]["posture"], 1);
  EXPECT_EQ(j["solutions"][1]["posture"], -1);
  for (const auto& s : j["solutions"]) {
    const double t1 = s["theta"][0], t2 = s["theta"][1];
    EXPECT_NEAR(0.2 * std::cos(t1) + 0.15 * std::cos(t1 + t2), 0.2, 1e-12);
    EXPECT_NEAR(0.2 * std::sin(t1) + 0.15 * std::sin(t1 + t2), 0.1, 1e-12);
    EXPECT_NEAR(s["det_j"].get<double>(), 0.2 * 0.15 * std::sin(t2), 1e-15);
    EXPECT_NEAR(s["index_j"].get<double>(), std::abs(std::sin(t2)), 1e-15);
    EXPECT_EQ(s["p"].size(), 2u);
  }
}

TEST(CliKinematicsTest, SerialDirectWrapsAnglesToMinusPiPi) {
  const Result r = RunCli("kinematics serial --lengths 0.2,0.15 --dk 7,-4");
  ASSERT_EQ(r.exit_code, 0);
  const auto s = nlohmann::json::parse(r.out)["solutions"][0];
  EXPECT_NEAR(s["theta"][0].get<double>(), 7 - 2 * M_PI, 1e-12);
  EXPECT_NEAR(s["theta"][1].get<double>(), -4 + 2 * M_PI, 1e-12);
  EXPECT_EQ(s["posture"], 1);
}

TEST(CliKinematicsTest, FiveBarInverseGivesFourWorkingModesAndDirectTwoAssemblyModes) {
  const Result ik = RunCli("kinematics fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --ik 0.05,0.2");
  ASSERT_EQ(ik.exit_code, 0);
  const auto j = nlohmann::json::parse(ik.out);
  EXPECT_EQ(j["mechanism"], "fivebar");
  ASSERT_EQ(j["solutions"].size(), 4u);
  const int expected[4][2] = {{1, 1}, {1, -1}, {-1, 1}, {-1, -1}};
  for (int i = 0; i < 4; ++i) {
    const auto& s = j["solutions"][i];
    EXPECT_EQ(s["working_mode"][0], expected[i][0]);
    EXPECT_EQ(s["working_mode"][1], expected[i][1]);
    EXPECT_NEAR(s["p"][0].get<double>(), 0.05, 1e-12);
    EXPECT_NEAR(s["p"][1].get<double>(), 0.2, 1e-12);
    const double t3 = s["theta3"], t4 = s["theta4"];
    EXPECT_NEAR(s["index_a"].get<double>(), std::abs(std::sin(t4 - t3)), 1e-15);
    EXPECT_EQ(s["assembly_mode"].get<int>(), std::sin(t4 - t3) >= 0 ? 1 : -1);
  }
  const Result dk = RunCli("kinematics fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --dk 1.5,1.6");
  ASSERT_EQ(dk.exit_code, 0);
  const auto d = nlohmann::json::parse(dk.out)["solutions"];
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0]["assembly_mode"], 1);
  EXPECT_EQ(d[1]["assembly_mode"], -1);
}

TEST(CliKinematicsTest, UnreachablePointGivesAnEmptyListAndExitZero) {
  const Result r = RunCli("kinematics serial --lengths 0.2,0.15 --ik 1,1");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_TRUE(nlohmann::json::parse(r.out)["solutions"].empty());
  const Result f = RunCli("kinematics fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --dk 3.14159,0");
  ASSERT_EQ(f.exit_code, 0);
  EXPECT_TRUE(nlohmann::json::parse(f.out)["solutions"].empty());
}

TEST(CliKinematicsTest, BadArgumentsGiveOneLineAndExitTwo) {
  const char* bad[] = {
      "kinematics serial --lengths -0.2,0.15 --ik 0.1,0.1",           // negative length
      "kinematics serial --lengths 0.2 --ik 0.1,0.1",                 // too few lengths
      "kinematics serial --lengths 0.2,abc --ik 0.1,0.1",             // not a number
      "kinematics serial --lengths 0.2,0.15",                         // neither --dk nor --ik
      "kinematics serial --lengths 0.2,0.15 --dk 1,2 --ik 1,2",       // both
      "kinematics fivebar --lengths 1,0.12,0.12,0.16,0.16 --ik 0,0",  // cannot assemble
      "kinematics fivebar --lengths 0.1,0.12,0.12,0.16,nan --ik 0,0",
      "kinematics wheel --lengths 1,1 --ik 0,0",                    // unknown mechanism
      "kinematics serial --lengths 0.2,0.15 --ik 0.1,0.1 --bogus",  // unknown flag
  };
  for (const char* args : bad) {
    const Result r = RunCli(args, true);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << "\n" << r.out;
  }
  EXPECT_NE(RunCli("kinematics serial --lengths -0.2,0.15 --ik 0.1,0.1", true).out.find("serial.l1"),
            std::string::npos);
}

// Messages quote values as they were typed, and say what is wrong with a number that is finite but out of
// a double's normal range.
TEST(CliKinematicsTest, MessagesShowTheValueAsGiven) {
  const Result l = RunCli("kinematics serial --lengths 10.0000001,10 --ik 0.2,0.1", true);
  EXPECT_EQ(l.exit_code, 2);
  EXPECT_NE(l.out.find("at most 10 [m], got 10.0000001"), std::string::npos) << l.out;
  const Result sub = RunCli("kinematics serial --lengths 1e-320,0.1 --ik 0.2,0.1", true);
  EXPECT_EQ(sub.exit_code, 2);
  EXPECT_NE(sub.out.find("'1e-320' is too close to zero for a double"), std::string::npos) << sub.out;
  EXPECT_EQ(sub.out.find("not a finite number"), std::string::npos) << sub.out;
  const Result big = RunCli("kinematics serial --lengths 1e400,0.1 --ik 0.2,0.1", true);
  EXPECT_NE(big.out.find("'1e400' is too large for a double"), std::string::npos) << big.out;
  const Result nan = RunCli("kinematics serial --lengths nan,0.1 --ik 0.2,0.1", true);
  EXPECT_NE(nan.out.find("'nan' is not a finite number"), std::string::npos) << nan.out;
}

TEST(CliKinematicsTest, HelpExistsOnEveryVerb) {
  for (const char* args : {"--help", "kinematics --help", "kinematics serial --help", "kinematics fivebar --help"}) {
    const Result r = RunCli(args);
    EXPECT_EQ(r.exit_code, 0) << args;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << args;
  }
}

// "singular" means one thing in both directions: direct kinematics at a singular configuration says so, and
// inverse kinematics at its end-effector point says so of the same configuration (and the converse).
TEST(CliKinematicsTest, DirectAndInverseAgreeOnSingularPoints) {
  // Serial: theta2 = 0 (stretched) and pi (folded) are singular, det J = 0; 0.7 is not.
  for (const char* theta : {"0.5,0", "0.5,3.141592653589793", "-1,0", "0.5,0.7"}) {
    SCOPED_TRACE(theta);
    const Result dk = RunCli(std::string("kinematics serial --lengths 0.2,0.15 --dk ") + theta);
    ASSERT_EQ(dk.exit_code, 0) << dk.out;
    const auto d = nlohmann::json::parse(dk.out)["solutions"][0];
    const bool singular = std::abs(d["det_j"].get<double>()) < 1e-12;
    EXPECT_EQ(d["singular"].get<bool>(), singular) << dk.out;
    char point[96];
    std::snprintf(point, sizeof(point), "%.17g,%.17g", d["p"][0].get<double>(), d["p"][1].get<double>());
    const Result ik = RunCli(std::string("kinematics serial --lengths 0.2,0.15 --ik ") + point);
    ASSERT_EQ(ik.exit_code, 0) << ik.out;
    bool found = false;
    const auto ik_json = nlohmann::json::parse(ik.out);
    for (const auto& s : ik_json["solutions"]) {
      if (std::abs(std::remainder(s["theta"][0].get<double>() - d["theta"][0].get<double>(), 2 * M_PI)) < 1e-6 &&
          std::abs(std::remainder(s["theta"][1].get<double>() - d["theta"][1].get<double>(), 2 * M_PI)) < 1e-6) {
        found = true;
        EXPECT_EQ(s["singular"].get<bool>(), singular) << ik.out;
      }
    }
    EXPECT_TRUE(found) << ik.out;
  }
  // Five-bar: every configuration inverse kinematics returns, sent back through direct kinematics, carries the
  // same "singular" (a point on the reach boundary: a leg stretched, a type-1 singularity).
  // The point of a direct singularity first: at theta = (0.9 pi, 0.50178...) |B1 B2| = L3 + L4, the distal
  // links aligned, one assembly (det A = 0).
  const Result aligned =
      RunCli("kinematics fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --dk 2.827433388230814,0.5017842708848097");
  ASSERT_EQ(aligned.exit_code, 0) << aligned.out;
  const auto a0 = nlohmann::json::parse(aligned.out)["solutions"][0];
  EXPECT_TRUE(a0["singular"].get<bool>()) << aligned.out;
  char at[96];
  std::snprintf(at, sizeof(at), "%.17g,%.17g", a0["p"][0].get<double>(), a0["p"][1].get<double>());
  for (const std::string& point : {std::string(at), std::string("0.05,0.2"), std::string("-0.05,0.15")}) {
    SCOPED_TRACE(point);
    const Result ik = RunCli("kinematics fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --ik " + point);
    ASSERT_EQ(ik.exit_code, 0) << ik.out;
    const auto ik_json = nlohmann::json::parse(ik.out);
    for (const auto& s : ik_json["solutions"]) {
      char theta[96];
      std::snprintf(theta, sizeof(theta), "%.17g,%.17g", s["theta"][0].get<double>(), s["theta"][1].get<double>());
      const Result dk = RunCli(std::string("kinematics fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --dk ") + theta);
      ASSERT_EQ(dk.exit_code, 0) << dk.out;
      bool found = false;
      const auto dk_json = nlohmann::json::parse(dk.out);
      for (const auto& d : dk_json["solutions"]) {
        if (std::abs(d["p"][0].get<double>() - s["p"][0].get<double>()) < 1e-9 &&
            std::abs(d["p"][1].get<double>() - s["p"][1].get<double>()) < 1e-9) {
          found = true;
          EXPECT_EQ(d["singular"].get<bool>(), s["singular"].get<bool>()) << ik.out << dk.out;
        }
      }
      EXPECT_TRUE(found) << ik.out << dk.out;
    }
  }
}

}  // namespace

// On a singular point the inverse kinematics has a double root: it is listed once, marked singular (the
// issue's report: posture +1 twice). Away from it both postures are listed, not singular.
TEST(CliKinematicsTest, SingularPointGivesTheDoubleRootOnceMarkedSingular) {
  const Result r = RunCli(
      "kinematics serial --lengths 0.3774520460832029,0.5129956936874503 --ik "
      "0.13553165905047354,-0.0018027204138786413");
  ASSERT_EQ(r.exit_code, 0);
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["solutions"].size(), 1u) << r.out;
  EXPECT_TRUE(j["solutions"][0]["singular"].get<bool>());
  EXPECT_LT(std::abs(j["solutions"][0]["det_j"].get<double>()), 1e-6);
  const Result regular = RunCli("kinematics serial --lengths 0.2,0.15 --ik 0.2,0.1");
  for (const auto& s : nlohmann::json::parse(regular.out)["solutions"]) EXPECT_FALSE(s["singular"].get<bool>());
}

TEST(CliKinematicsTest, FiveBarStretchedLegAndAlignedDistalLinksGiveDoubleRootsOnce) {
  // Leg 1 stretched (|E - A1| = l1 + l3 = 0.28, a rounding inside, at 60 deg; leg 2 reaches it): the working
  // modes (+, s2) and (-, s2) coincide.
  const double a = 60.0 * M_PI / 180.0, r = 0.28 * (1.0 - 1e-15);
  char ik_arg[128];
  std::snprintf(ik_arg, sizeof(ik_arg), "%.17g,%.17g", r * std::cos(a), r * std::sin(a));
  const Result ik = RunCli(std::string("kinematics fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --ik ") + ik_arg);
  ASSERT_EQ(ik.exit_code, 0) << ik.out;
  const auto ji = nlohmann::json::parse(ik.out);
  ASSERT_EQ(ji["solutions"].size(), 2u) << ik.out;
  for (const auto& s : ji["solutions"]) EXPECT_TRUE(s["singular"].get<bool>()) << ik.out;
  // theta1 = pi, cos theta2 = 0.75: |B1 B2| = l3 + l4, the distal links aligned: both assembly modes coincide.
  char dk[128];
  std::snprintf(dk, sizeof(dk), "%.17g,%.17g", M_PI, std::acos(0.75));
  const Result d = RunCli(std::string("kinematics fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --dk ") + dk);
  ASSERT_EQ(d.exit_code, 0) << d.out;
  const auto jd = nlohmann::json::parse(d.out);
  ASSERT_EQ(jd["solutions"].size(), 1u) << d.out;
  EXPECT_TRUE(jd["solutions"][0]["singular"].get<bool>());
  const Result regular = RunCli("kinematics fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --dk 1.5,1.6");
  const auto jr = nlohmann::json::parse(regular.out);
  EXPECT_EQ(jr["solutions"].size(), 2u);
  for (const auto& s : jr["solutions"]) EXPECT_FALSE(s["singular"].get<bool>());
}
