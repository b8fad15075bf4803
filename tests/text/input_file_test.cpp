// Tests scenes/src/input_file.cpp: only regular files are read, never blocking, within a cap; BOM and CRLF.
#include "kinhaptics/text/input_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <string>

#include "test_util.h"

namespace kinhaptics::text {
namespace {

TEST(InputFileTest, ReadsARegularFileDroppingTheBomAndCrlf) {
  const test::TempPath file("in.txt");
  test::WriteFile(file.str(), "\xEF\xBB\xBFline one\r\nline two\r\n\"a\rb\"\n");
  std::string text = "stale";
  ASSERT_FALSE(ReadInputFile(file.str(), "scene file", kMaxSceneFileBytes, &text).has_value());
  EXPECT_EQ(text, "line one\nline two\n\"a\rb\"\n");  // a lone CR is data, not a line end
}

// A FIFO with no writer would block a plain open; devices never end (/dev/zero) or fail (/dev/full).
TEST(InputFileTest, RefusesEverySpecialFileWithoutBlocking) {
  const test::TempPath fifo("in.fifo");
  ASSERT_EQ(::mkfifo(fifo.str().c_str(), 0600), 0);
  const struct {
    std::string path, expected;
  } cases[] = {{fifo.str(), "is a FIFO (named pipe), not a scene file"},
               {"/dev/zero", "is a character device, not a scene file"},
               {"/dev/urandom", "is a character device, not a scene file"},
               {"/dev/full", "is a character device, not a scene file"},
               {"/dev/null", "is a character device, not a scene file"},
               {"/tmp", "is a folder, not a scene file"}};
  for (const auto& c : cases) {
    std::string text;
    const auto why = ReadInputFile(c.path, "scene file", kMaxSceneFileBytes, &text);
    ASSERT_TRUE(why.has_value()) << c.path;
    EXPECT_EQ(*why, c.expected) << c.path;
    EXPECT_TRUE(text.empty());
    EXPECT_EQ(SpecialFileKind(c.path) + ", not a scene file", c.expected.substr(3)) << c.path;
  }
}

TEST(InputFileTest, RefusesAFileOverTheCapNamingTheCap) {
  const test::TempPath file("big.txt");
  test::WriteFile(file.str(), std::string(101, 'x'));
  std::string text;
  const auto why = ReadInputFile(file.str(), "script file", 100, &text);
  ASSERT_TRUE(why.has_value());
  EXPECT_EQ(*why, "is larger than the 100 bytes cap on a script file (got 101 bytes)");
  EXPECT_TRUE(text.empty());
  EXPECT_FALSE(ReadInputFile(file.str(), "script file", 101, &text).has_value());
  EXPECT_EQ(text.size(), 101u);
  test::WriteFile(file.str(), std::string(kMaxSceneFileBytes + 1, 'x'));
  const auto mib = ReadInputFile(file.str(), "scene file", kMaxSceneFileBytes, &text);
  ASSERT_TRUE(mib.has_value());
  EXPECT_EQ(*mib, "is larger than the 1 MiB cap on a scene file (got 1048577 bytes)");
}

TEST(InputFileTest, GivesTheSystemsReasonAndRefusesAnEmptyPath) {
  std::string text;
  EXPECT_EQ(ReadInputFile("/nonexistent/k.toml", "scene file", 10, &text).value_or(""),
            "cannot be opened: No such file or directory");
  EXPECT_EQ(ReadInputFile("", "scene file", 10, &text).value_or(""), "expected a scene file path, got ''");
}

TEST(InputFileTest, NormalizeKeepsTextWithoutBomOrCr) {
  EXPECT_EQ(NormalizeInputText("a\nb"), "a\nb");
  EXPECT_EQ(NormalizeInputText("\xEF\xBB\xBF"), "");
  EXPECT_EQ(NormalizeInputText("x\xEF\xBB\xBF"), "x\xEF\xBB\xBF");  // only a leading BOM is one
  EXPECT_EQ(NormalizeInputText("\r\n\r\n\r"), "\n\n\r");
}

}  // namespace
}  // namespace kinhaptics::text
