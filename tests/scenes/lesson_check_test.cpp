// Tests scenes/src/lesson_check.cpp and the `check` verb (cli/src/cli_check.cpp): every shipped case's claim is
// proved, and three deliberately wrong lessons fail with the reason that makes them wrong.
#include "kinhaptics/scenes/lesson_check.h"

#include <gtest/gtest.h>

#include <string>
#include <variant>
#include <vector>

#include "kinhaptics/scenes/scene.h"
#include "test_util.h"

namespace kinhaptics::scenes {
namespace {

Scene Load(const std::string& path) {
  SceneResult r = LoadScene(path);
  if (auto* e = std::get_if<ParseError>(&r)) {
    ADD_FAILURE() << e->ToString();
    return {};
  }
  return std::get<Scene>(std::move(r));
}

std::string Data(const std::string& name) { return std::string(KINHAPTICS_SCENES_TEST_DATA) + "/" + name; }

TEST(LessonCheckTest, EveryShippedCaseHoldsItsClaim) {
  int claims = 0;
  for (const auto& f : test::ShippedScenes()) {
    const Scene s = Load(f);
    for (const CaseCheck& c : CheckScene(s)) {
      EXPECT_TRUE(c.holds) << f << ": " << ToString(c);
      if (c.claim != "none") ++claims;
    }
  }
  EXPECT_GE(claims, 10);
}

// One checker over a scene's cases shares each mechanism's map between them: the same verdicts and evidence,
// word for word, as a fresh check of each case alone, in any order (the default scene's cases backwards).
TEST(LessonCheckTest, ASharedCheckerGivesEachCaseItsOwnVerdict) {
  for (const auto& f : test::ShippedScenes()) {
    const Scene s = Load(f);
    LessonChecker checker(s);
    for (auto c = s.cases.rbegin(); c != s.cases.rend(); ++c) {
      EXPECT_EQ(ToString(checker.Check(*c)), ToString(CheckCase(s, *c))) << f << ": " << c->name;
    }
  }
}

TEST(LessonCheckTest, CloseEvidenceNamesTheLowestDefinerBelowF1) {
  const Scene s = DefaultScene();
  const CaseCheck c = CheckCase(s, *s.FindCase("close", engine::MechanismKind::kFiveBar));
  ASSERT_TRUE(c.holds) << ToString(c);
  EXPECT_NE(c.evidence.find("every path's lowest definer is at most 0."), std::string::npos) << c.evidence;
  EXPECT_NE(c.evidence.find("<= f1 - 0.05 = 0.45"), std::string::npos) << c.evidence;
}

// The five-bar's close case claimed smooth: origin and target share an aspect, but every way dips into the
// friction zone (the best path's lowest definer is about 0.3 < f1 = 0.5; `run` feels friction the whole
// way). The documented rule (scenes/README.md, as the tests prove it) is that the scripted path keeps the
// definer above f1: the claim fails, naming where the path meets friction.
TEST(LessonCheckTest, AFalseSmoothClaimFails) {
  Scene s = DefaultScene();
  StudyCase c = *s.FindCase("close", engine::MechanismKind::kFiveBar);
  c.claim = 1;
  const CaseCheck r = CheckCase(s, c);
  EXPECT_FALSE(r.holds) << ToString(r);
  EXPECT_NE(r.evidence.find("the scripted path meets friction"), std::string::npos) << r.evidence;
}

// A close claim needs origin and target outside the friction zone and no chain of cells above f1 - 0.05:
// with f1 raised to 0.95 the five-bar's close case starts in the friction zone (its claim fails), and with f1
// at 0.33 its best path (lowest about 0.305) is within the margin of f1 (not shown to be close).
TEST(LessonCheckTest, AFalseCloseClaimFails) {
  for (const double f1 : {0.95, 0.33}) {
    Scene s = DefaultScene();
    s.fivebar.params.friction.f1 = f1;
    s.fivebar.params.friction.f2 = 0.1;
    const CaseCheck r = CheckCase(s, *s.FindCase("close", engine::MechanismKind::kFiveBar));
    EXPECT_FALSE(r.holds) << "f1 = " << f1 << ": " << ToString(r);
  }
}

// No case satisfies two contradictory claims: each shipped case, claimed smooth and claimed close, holds at
// most one of them (and the shipped smooth and close cases hold exactly their own).
TEST(LessonCheckTest, NoCaseIsBothSmoothAndClose) {
  for (const auto& f : test::ShippedScenes()) {
    const Scene s = Load(f);
    std::vector<StudyCase> both;
    for (const StudyCase& c : s.cases) {
      both.push_back(c);
      both.back().claim = 1;
      both.push_back(c);
      both.back().claim = 2;
    }
    std::vector<const StudyCase*> cases;
    for (const StudyCase& c : both) cases.push_back(&c);
    const std::vector<CaseCheck> checks = CheckCases(s, cases);
    for (std::size_t i = 0; i < s.cases.size(); ++i) {
      const CaseCheck& a = checks[2 * i];
      const CaseCheck& b = checks[2 * i + 1];
      EXPECT_FALSE(a.holds && b.holds) << f << ": " << ToString(a) << "\n" << ToString(b);
      if (s.cases[i].claim == 1) {
        EXPECT_TRUE(a.holds) << ToString(a);
      }
      if (s.cases[i].claim == 2) {
        EXPECT_TRUE(b.holds) << ToString(b);
      }
    }
  }
}

struct WrongLesson {
  const char* file;
  const char* claim;
  const char* reason;
};

TEST(LessonCheckTest, ThreeWrongLessonsFailWithTheRightReason) {
  const WrongLesson wrong[] = {
      {"wrong_smooth.toml", "smooth", "origin and target lie in different aspects of working mode (+,+)"},
      {"wrong_close.toml", "close", "a path avoids the friction zone"},
      {"wrong_mode_change.toml", "mode_change", "a path joins origin and target in the start mode posture +1"},
  };
  for (const WrongLesson& w : wrong) {
    const Scene s = Load(Data(w.file));
    ASSERT_EQ(s.cases.size(), 1u) << w.file;
    const CaseCheck c = CheckCase(s, s.cases[0]);
    EXPECT_FALSE(c.holds) << w.file << ": " << ToString(c);
    EXPECT_EQ(c.claim, w.claim) << w.file;
    EXPECT_NE(c.evidence.find(w.reason), std::string::npos) << w.file << ": " << c.evidence;
    // The verb: one line saying what is wrong, exit 1.
    const test::Process p = test::RunHeadless("check '" + Data(w.file) + "'", false);
    EXPECT_EQ(p.exit_code, 1) << p.out;
    EXPECT_NE(p.out.find(std::string(w.claim) + " FAILS: " + w.reason), std::string::npos) << p.out;
  }
}

TEST(LessonCheckTest, VerbPassesTheShippedScenesAndRejectsBadInput) {
  for (const auto& f : test::ShippedScenes()) {
    const test::Process p = test::RunHeadless("check '" + f + "'", false);
    EXPECT_EQ(p.exit_code, 0) << f << "\n" << p.out;
    EXPECT_EQ(p.out.find("FAILS"), std::string::npos) << p.out;
  }
  const std::string def = std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml";
  const test::Process one = test::RunHeadless("check '" + def + "' --case close --mechanism serial", false);
  EXPECT_EQ(one.exit_code, 0);
  EXPECT_EQ(std::count(one.out.begin(), one.out.end(), '\n'), 1) << one.out;
  EXPECT_EQ(one.out.rfind("serial/close: close holds", 0), 0u) << one.out;
  const test::Process none = test::RunHeadless("check '" + def + "' --case nope", true);
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.out.find("--case: no case named 'nope'"), std::string::npos) << none.out;
  const test::Process bad = test::RunHeadless("check '" + Data("syntax_error.toml") + "'", true);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("syntax_error.toml:"), std::string::npos) << bad.out;
}

}  // namespace
}  // namespace kinhaptics::scenes
