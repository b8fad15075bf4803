// Tests scenes/src/number_text.cpp: a typed number is one finite double, or the reason quotes it as given.
#include "kinhaptics/text/number_text.h"

#include <gtest/gtest.h>

namespace kinhaptics::text {
namespace {

TEST(NumberTextTest, ReadsDecimalNumbersWithSurroundingSpaces) {
  std::string why;
  EXPECT_EQ(ParseNumberText("0.25", &why), 0.25);
  EXPECT_EQ(ParseNumberText(" -1e-3 ", &why), -1e-3);
  EXPECT_EQ(ParseNumberText("0", &why), 0.0);
  EXPECT_EQ(ParseNumberText("2.2250738585072014e-308", &why), 2.2250738585072014e-308);  // smallest normal
  EXPECT_TRUE(why.empty()) << why;
}

TEST(NumberTextTest, SaysWhatIsWrong) {
  const struct {
    const char* text;
    const char* why;
  } cases[] = {{"", "'' is not a number"},
               {"abc", "'abc' is not a number"},
               {"1.5x", "'1.5x' is not a number"},
               {"1,5", "'1,5' is not a number"},
               {"nan", "'nan' is not a finite number"},
               {"-inf", "'-inf' is not a finite number"},
               {"1e400", "'1e400' is too large for a double (at most about 1.8e308)"},
               {"-1e400", "'-1e400' is too large for a double (at most about 1.8e308)"},
               {"1e-320", "'1e-320' is too close to zero for a double (a non-zero value needs |v| >= 2.2e-308)"},
               {"1e-999", "'1e-999' is too close to zero for a double (a non-zero value needs |v| >= 2.2e-308)"},
               {"a\nb", "'a?b' is not a number"}};
  for (const auto& c : cases) {
    std::string why;
    EXPECT_FALSE(ParseNumberText(c.text, &why).has_value()) << c.text;
    EXPECT_EQ(why, c.why) << c.text;
  }
}

}  // namespace
}  // namespace kinhaptics::text
