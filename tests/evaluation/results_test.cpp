// Tests evaluation/src/results.cpp: the results CSV (append with header, quoting, exact numbers, cut files).
#include "kinhaptics/evaluation/results.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <vector>

#include "test_util.h"

namespace kinhaptics::evaluation {
namespace {

TrialResult Row(const std::string& participant, double time) {
  TrialResult r;
  r.timestamp = "2026-12-13T10:00:00Z";
  r.participant = participant;
  r.scene = "scenes/default.toml";
  r.case_name = "smooth";
  r.mechanism = "serial";
  r.device = "mouse";
  r.force_feedback = false;
  r.behaviour = "kinematic";
  r.reached = true;
  r.time_s = time;
  r.index_min = 0.1 + time / 1000;
  r.index_max = 0.987654321012345;
  r.path_length_m = 0.256;
  r.force_max_n = 1.0 / 3.0;
  return r;
}

void ExpectSame(const TrialResult& a, const TrialResult& b) {
  EXPECT_EQ(a.timestamp, b.timestamp);
  EXPECT_EQ(a.participant, b.participant);
  EXPECT_EQ(a.scene, b.scene);
  EXPECT_EQ(a.case_name, b.case_name);
  EXPECT_EQ(a.mechanism, b.mechanism);
  EXPECT_EQ(a.device, b.device);
  EXPECT_EQ(a.force_feedback, b.force_feedback);
  EXPECT_EQ(a.behaviour, b.behaviour);
  EXPECT_EQ(a.reached, b.reached);
  EXPECT_EQ(a.time_s, b.time_s);  // 17 significant digits: the same double back
  EXPECT_EQ(a.index_min, b.index_min);
  EXPECT_EQ(a.index_max, b.index_max);
  EXPECT_EQ(a.path_length_m, b.path_length_m);
  EXPECT_EQ(a.force_max_n, b.force_max_n);
}

TEST(ResultsTest, AppendWritesTheHeaderOnceAndReadsBackExactly) {
  test::TempPath file("results.csv");
  const TrialResult a = Row("p01", 5.662000000000225), b = Row("p02, \"the second\"", 4.25);
  ASSERT_FALSE(AppendResult(file.str(), a).has_value());
  ASSERT_FALSE(AppendResult(file.str(), b).has_value());
  const std::string text = test::ReadFile(file.str());
  EXPECT_EQ(text.rfind(ResultsHeader() + "\n", 0), 0u);
  EXPECT_EQ(text.find(ResultsHeader(), 1), std::string::npos);
  ResultsFile rf;
  ASSERT_FALSE(ReadResults(file.str(), &rf).has_value());
  ASSERT_EQ(rf.rows.size(), 2u);
  EXPECT_EQ(rf.skipped, 0);
  ExpectSame(rf.rows[0], a);
  ExpectSame(rf.rows[1], b);  // the comma and quotes survive quoting
}

// A crash mid-write leaves a last row without its newline: every complete row is kept, at every cut point.
TEST(ResultsTest, FileCutShortMidRowKeepsEveryCompleteRow) {
  std::string text = ResultsHeader() + "\n";
  for (int i = 0; i < 3; ++i) text += FormatResultRow(Row("p" + std::to_string(i), 3.0 + i)) + "\n";
  const std::string last = FormatResultRow(Row("cut", 9.0)) + "\n";
  for (std::size_t cut = 0; cut < last.size(); ++cut) {
    ResultsFile rf;
    ASSERT_FALSE(ParseResults(text + last.substr(0, cut), "cut.csv", &rf).has_value());
    // Cut just before its newline, the last row is whole: a row (an editor that drops the final newline).
    const bool whole = cut == last.size() - 1;
    ASSERT_EQ(rf.rows.size(), whole ? 4u : 3u) << "cut after " << cut << " bytes";
    EXPECT_EQ(rf.rows[2].participant, "p2");
    EXPECT_EQ(rf.skipped, cut == 0 || whole ? 0 : 1);
  }
  ResultsFile whole;
  ASSERT_FALSE(ParseResults(text + last, "whole.csv", &whole).has_value());
  EXPECT_EQ(whole.rows.size(), 4u);
}

TEST(ResultsTest, FileCutInsideTheHeaderHasNoRows) {
  ResultsFile rf;
  EXPECT_FALSE(ParseResults(ResultsHeader().substr(0, 20), "h.csv", &rf).has_value());
  EXPECT_TRUE(rf.rows.empty());
  EXPECT_FALSE(ParseResults("", "empty.csv", &rf).has_value());
  EXPECT_TRUE(rf.rows.empty());
}

TEST(ResultsTest, MalformedRowIsSkippedAndNamed) {
  const std::string text =
      ResultsHeader() + "\n" + FormatResultRow(Row("a", 1)) + "\nnot,a,row\n" + FormatResultRow(Row("b", 2)) + "\n";
  ResultsFile rf;
  ASSERT_FALSE(ParseResults(text, "m.csv", &rf).has_value());
  EXPECT_EQ(rf.rows.size(), 2u);
  EXPECT_EQ(rf.skipped, 1);
  ASSERT_EQ(rf.problems.size(), 1u);
  EXPECT_EQ(rf.problems[0].rfind("m.csv:4:", 0), 0u) << rf.problems[0];  // lines 1-2: the header
}

// A row with impossible values is dropped with the column named, and the others are kept.
TEST(ResultsTest, ImpossibleValuesAreDroppedNamingTheColumn) {
  const std::string good = FormatResultRow(Row("p01", 5.0));
  // The row with one column (0-based: 8 reached, 9 time_s, 11 index_max) replaced.
  auto with = [&](int column, const std::string& value) {
    std::vector<std::string> cols;
    std::stringstream row(good);
    for (std::string c; std::getline(row, c, ',');) cols.push_back(c);
    cols[static_cast<std::size_t>(column)] = value;
    std::string out;
    for (std::size_t i = 0; i < cols.size(); ++i) out += (i ? "," : "") + cols[i];
    return out;
  };
  const std::string text = ResultsHeader() + "\n" + good + "\n" + with(9, "nan") + "\n" + with(9, "-5") + "\n" +
                           with(11, "inf") + "\n" + with(8, "2") + "\n";
  ResultsFile rf;
  ASSERT_FALSE(ParseResults(text, "r.csv", &rf).has_value());
  EXPECT_EQ(rf.rows.size(), 1u);
  ASSERT_EQ(rf.problems.size(), 4u);  // lines 1-2: the schema line and the columns
  EXPECT_EQ(rf.problems[0], "r.csv:4: time_s must be a number in [0, 1e+06] (got 'nan'), dropped");
  EXPECT_EQ(rf.problems[1], "r.csv:5: time_s must be a number in [0, 1e+06] (got '-5'), dropped");
  EXPECT_EQ(rf.problems[2], "r.csv:6: index_max must be a number in [0, 1] (got 'inf'), dropped");
  EXPECT_EQ(rf.problems[3], "r.csv:7: reached is not 0 or 1, dropped");
}

TEST(ResultsTest, WrongHeaderIsAnError) {
  ResultsFile rf;
  const auto e = ParseResults("a,b,c\n1,2,3\n", "x.csv", &rf);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->rfind("x.csv:1: not a kinhaptics results file", 0), 0u) << *e;
}

TEST(ResultsTest, AppendingToAForeignFileIsRefusedAndLeavesItAlone) {
  const test::TempPath file("foreign.csv");
  const std::string foreign = "name,score\nalice,3\n";
  test::WriteFile(file.str(), foreign);
  const auto e = AppendResult(file.str(), Row("a", 1));
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(*e, file.str() + ":1: not a kinhaptics results file (first line 'name,score'); nothing appended");
  EXPECT_EQ(test::ReadFile(file.str()), foreign);
  // A file holding only our header (the first row was never written) takes rows.
  test::WriteFile(file.str(), ResultsHeader() + "\n");
  EXPECT_FALSE(AppendResult(file.str(), Row("a", 1)).has_value());
  ResultsFile rf;
  ASSERT_FALSE(ReadResults(file.str(), &rf).has_value());
  EXPECT_EQ(rf.rows.size(), 1u);
}

// Files that are ours but unusual: a CRLF header (edited on Windows), a header without its newline, a file
// cut inside its header by a crash; and one that only starts like ours. Append and Check agree with each
// other and with ReadResults.
TEST(ResultsTest, AppendAndCheckAgreeWithReadOnUnusualHeaders) {
  const std::string h = ResultsHeader();
  const struct {
    const char* what;
    std::string content;
    bool ours;
  } cases[] = {{"crlf header", h + "\r\n", true},
               {"header without newline", h, true},
               {"cut inside the header", h.substr(0, 30), true},
               {"header and more on its line", h + ",extra\n", false}};
  for (const auto& c : cases) {
    const test::TempPath file("unusual.csv");
    test::WriteFile(file.str(), c.content);
    EXPECT_EQ(CheckResultsFile(file.str()).has_value(), !c.ours) << c.what;
    const auto e = AppendResult(file.str(), Row("a", 1));
    EXPECT_EQ(e.has_value(), !c.ours) << c.what << ": " << e.value_or("");
    if (!c.ours) {
      EXPECT_EQ(test::ReadFile(file.str()), c.content) << c.what << ": left alone";
      continue;
    }
    ResultsFile rf;
    ASSERT_FALSE(ReadResults(file.str(), &rf).has_value()) << c.what;
    EXPECT_EQ(rf.rows.size(), 1u) << c.what;
    EXPECT_TRUE(rf.problems.empty()) << c.what;
  }
}

TEST(ResultsTest, CheckResultsFileNamesWhatIsWrong) {
  const test::TempPath file("check.csv");
  EXPECT_FALSE(CheckResultsFile(file.str()).has_value());  // new file in an existing folder
  test::WriteFile(file.str(), "name,score\n");
  const auto foreign = CheckResultsFile(file.str());
  ASSERT_TRUE(foreign.has_value());
  EXPECT_EQ(*foreign, file.str() + ":1: not a kinhaptics results file (first line 'name,score')");
  test::WriteFile(file.str(), ResultsHeader() + "\n");
  EXPECT_FALSE(CheckResultsFile(file.str()).has_value());
  const auto no_folder = CheckResultsFile("/nonexistent-kinhaptics-dir/r.csv");
  ASSERT_TRUE(no_folder.has_value());
  EXPECT_EQ(*no_folder, "/nonexistent-kinhaptics-dir/r.csv: the folder /nonexistent-kinhaptics-dir does not exist");
  EXPECT_TRUE(CheckResultsFile("").has_value());
  EXPECT_TRUE(CheckResultsFile("/tmp").has_value());
}

TEST(ResultsTest, UnwritablePathIsReportedNotThrown) {
  const auto e = AppendResult("/nonexistent/dir/results.csv", Row("a", 1));
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->find("/nonexistent/dir/results.csv"), std::string::npos);
}

// A crash cut the last row at any byte: the next trial still starts on its own line, every complete row
// before it and the new row are read back, and the cut row (when anything of it was written) is dropped.
TEST(ResultsTest, AppendAfterARowCutAtEveryByteKeepsEveryCompleteRowAndTheNewOne) {
  std::string before = ResultsHeader() + "\n";
  for (int i = 0; i < 3; ++i) before += FormatResultRow(Row("p" + std::to_string(i), 3.0 + i)) + "\n";
  const std::string cut_row = FormatResultRow(Row("cut", 9.0)) + "\n";
  const TrialResult added = Row("new", 7.5);
  for (std::size_t cut = 0; cut <= cut_row.size(); ++cut) {
    const test::TempPath file("cut.csv");
    test::WriteFile(file.str(), before + cut_row.substr(0, cut));
    ASSERT_FALSE(AppendResult(file.str(), added).has_value()) << "cut after " << cut << " bytes";
    ResultsFile rf;
    ASSERT_FALSE(ReadResults(file.str(), &rf).has_value());
    const bool whole = cut + 1 >= cut_row.size();  // the whole row, with or without its newline
    ASSERT_EQ(rf.rows.size(), whole ? 5u : 4u) << "cut after " << cut << " bytes";
    for (int i = 0; i < 3; ++i) EXPECT_EQ(rf.rows[static_cast<std::size_t>(i)].participant, "p" + std::to_string(i));
    if (whole) ExpectSame(rf.rows[3], Row("cut", 9.0));
    ExpectSame(rf.rows.back(), added);
    EXPECT_EQ(rf.skipped, cut == 0 || whole ? 0 : 1) << "cut after " << cut << " bytes";
    if (rf.skipped == 1) {
      EXPECT_NE(rf.problems[0].find(":6: row cut short"), std::string::npos) << rf.problems[0];  // 2 header lines
    }
  }
}

// Binary garbage after a valid header (a disk error, another program): appended rows still read back.
TEST(ResultsTest, AppendAfterBinaryGarbageKeepsTheNewRows) {
  std::string garbage;
  for (int i = 0; i < 600; ++i) garbage.push_back(static_cast<char>((i * 7919 + 13) % 256));
  garbage += "\xff\x00\"unclosed";  // and no newline at the end
  const test::TempPath file("garbage.csv");
  test::WriteFile(file.str(), ResultsHeader() + "\n" + FormatResultRow(Row("a", 1)) + "\n" + garbage);
  ASSERT_FALSE(AppendResult(file.str(), Row("b", 2)).has_value());
  ASSERT_FALSE(AppendResult(file.str(), Row("c", 3)).has_value());
  ResultsFile rf;
  ASSERT_FALSE(ReadResults(file.str(), &rf).has_value());
  ASSERT_EQ(rf.rows.size(), 3u);
  EXPECT_EQ(rf.rows[0].participant, "a");
  EXPECT_EQ(rf.rows[1].participant, "b");
  EXPECT_EQ(rf.rows[2].participant, "c");
  EXPECT_GE(rf.skipped, 1);
}

// One unclosed quote spoils its own line only.
TEST(ResultsTest, AnUnclosedQuoteDropsOnlyItsLine) {
  const std::string text = ResultsHeader() + "\n" + FormatResultRow(Row("a", 1)) + "\n" +
                           "2026-12-13T10:00:00Z,\"open,s.toml,smooth\n" + FormatResultRow(Row("b", 2)) + "\n" +
                           FormatResultRow(Row("c", 3)) + "\n";
  ResultsFile rf;
  ASSERT_FALSE(ParseResults(text, "q.csv", &rf).has_value());
  ASSERT_EQ(rf.rows.size(), 3u);
  EXPECT_EQ(rf.rows[2].participant, "c");
  ASSERT_EQ(rf.problems.size(), 1u);
  EXPECT_EQ(rf.problems[0], "q.csv:4: malformed row (a quote is not closed), dropped");  // 2 header lines
}

// A line break in a label is written as a space: one row stays one line.
TEST(ResultsTest, ALineBreakInALabelKeepsTheRowOnOneLine) {
  const std::string row = FormatResultRow(Row("two\nlines\r", 1));
  EXPECT_EQ(row.find_first_of("\r\n"), std::string::npos) << row;
  ResultsFile rf;
  ASSERT_FALSE(ParseResults(ResultsHeader() + "\n" + row + "\n", "l.csv", &rf).has_value());
  ASSERT_EQ(rf.rows.size(), 1u);
  EXPECT_EQ(rf.rows[0].participant, "two lines ");
}

// FIFOs and devices are refused by append, check and read alike, and none of them blocks.
TEST(ResultsTest, SpecialFilesAreRefusedWithoutBlocking) {
  const test::TempPath fifo("r.fifo");
  ASSERT_EQ(::mkfifo(fifo.str().c_str(), 0600), 0);
  for (const std::string& path : {fifo.str(), std::string("/dev/zero"), std::string("/dev/full")}) {
    const auto append = AppendResult(path, Row("a", 1));
    ASSERT_TRUE(append.has_value()) << path;
    EXPECT_NE(append->find(", not a results file; nothing appended"), std::string::npos) << *append;
    const auto check = CheckResultsFile(path);
    ASSERT_TRUE(check.has_value()) << path;
    EXPECT_NE(check->find(", not a results file"), std::string::npos) << *check;
    ResultsFile rf;
    const auto read = ReadResults(path, &rf);
    ASSERT_TRUE(read.has_value()) << path;
    EXPECT_EQ(read->rfind(path + ": is a ", 0), 0u) << *read;
  }
}

TEST(ResultsTest, TimestampIsIso8601Utc) {
  const std::string t = UtcTimestamp();
  ASSERT_EQ(t.size(), 20u);
  EXPECT_EQ(t[4], '-');
  EXPECT_EQ(t[10], 'T');
  EXPECT_EQ(t.back(), 'Z');
}

// The header carries the schema version; a schema-1 file (the columns line alone) is read but never appended
// to, a newer schema is refused, each with one line naming the file and the schema.
TEST(ResultsTest, HeaderCarriesTheSchemaVersion) {
  test::TempPath file("v2.csv");
  ASSERT_FALSE(AppendResult(file.str(), Row("a", 1)).has_value());
  const std::string text = test::ReadFile(file.str());
  EXPECT_EQ(text.rfind("#kinhaptics-results schema=3\ntimestamp,participant,", 0), 0u) << text;
  EXPECT_EQ(ResultsSchemaLine(kResultsSchemaVersion), "#kinhaptics-results schema=3");
}

// Schema 3 carries the friction law the trial felt (friction_c_n, friction_scale) and reads it back; a
// schema-2 file (the same columns up to force_error_max_n) is read, the law left as not recorded (c 0,
// scale 1), and never appended to.
TEST(ResultsTest, TheFeltFrictionLawIsWrittenAndSchemaTwoIsStillRead) {
  test::TempPath file("law.csv");
  TrialResult fitted = Row("a", 2);
  fitted.felt_c_n = 0.66;
  fitted.felt_scale = 0.44;
  ASSERT_FALSE(AppendResult(file.str(), fitted).has_value());
  ResultsFile rf;
  ASSERT_FALSE(ReadResults(file.str(), &rf).has_value());
  ASSERT_EQ(rf.rows.size(), 1u);
  EXPECT_EQ(rf.rows[0].felt_c_n, 0.66);
  EXPECT_EQ(rf.rows[0].felt_scale, 0.44);
  EXPECT_NE(test::ReadFile(file.str()).find(",force_error_max_n,friction_c_n,friction_scale\n"), std::string::npos);
  TrialResult bad = fitted;
  bad.felt_scale = 1.5;
  ASSERT_FALSE(ParseResults(ResultsHeader() + "\n" + FormatResultRow(bad) + "\n", "r.csv", &rf).has_value());
  EXPECT_TRUE(rf.rows.empty());
  ASSERT_EQ(rf.problems.size(), 1u);
  EXPECT_NE(rf.problems[0].find("friction_scale must be a number in [0, 1]"), std::string::npos) << rf.problems[0];

  test::TempPath v2("v2.csv");
  std::string v2_row = FormatResultRow(fitted);
  for (int k = 0; k < 2; ++k) v2_row.resize(v2_row.rfind(','));  // drop the 2 columns schema 3 added
  std::string v2_columns = ResultsColumns();
  for (int k = 0; k < 2; ++k) v2_columns.resize(v2_columns.rfind(','));
  test::WriteFile(v2.str(), "#kinhaptics-results schema=2\n" + v2_columns + "\n" + v2_row + "\n");
  ASSERT_FALSE(ReadResults(v2.str(), &rf).has_value());
  ASSERT_EQ(rf.rows.size(), 1u);
  EXPECT_EQ(rf.rows[0].time_s, 2.0);
  EXPECT_EQ(rf.rows[0].felt_c_n, 0.0);
  EXPECT_EQ(rf.rows[0].felt_scale, 1.0);
  const auto e = AppendResult(v2.str(), Row("new", 4));
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->find(v2.str() + ": results schema 2"), std::string::npos) << *e;
}

TEST(ResultsTest, SchemaOneIsReadButNotAppendedTo) {
  test::TempPath file("v1.csv");
  // Schema 1: its 14 columns (up to force_max_n) and no schema line; the later columns read as 0.
  const std::string v1_columns =
      "timestamp,participant,scene,case,mechanism,device,force_feedback,behaviour,reached,time_s,index_min,"
      "index_max,path_length_m,force_max_n";
  std::string v1_row = FormatResultRow(Row("old", 3));
  for (int k = 0; k < 6; ++k) v1_row.resize(v1_row.rfind(','));  // drop the 6 columns schemas 2 and 3 added
  test::WriteFile(file.str(), v1_columns + "\n" + v1_row + "\n");
  ResultsFile rf;
  ASSERT_FALSE(ReadResults(file.str(), &rf).has_value());
  ASSERT_EQ(rf.rows.size(), 1u);
  EXPECT_EQ(rf.rows[0].participant, "old");
  EXPECT_EQ(rf.rows[0].time_s, 3.0);
  const auto e = AppendResult(file.str(), Row("new", 4));
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->find(file.str() + ": results schema 1"), std::string::npos) << *e;
  EXPECT_NE(e->find("nothing appended"), std::string::npos) << *e;
  EXPECT_EQ(e->find('\n'), std::string::npos);
  EXPECT_TRUE(CheckResultsFile(file.str()).has_value());
  ASSERT_FALSE(ReadResults(file.str(), &rf).has_value());
  EXPECT_EQ(rf.rows.size(), 1u);  // unchanged
}

// The Haply has a device kind of its own: written and read back as "haply", next to the older kinds, in
// schema 2 and in a schema-1 file; a device the program does not know is dropped naming the column.
TEST(ResultsTest, HaplyTrialsReadBackAndUnknownDevicesAreDropped) {
  test::TempPath file("haply.csv");
  for (const char* d : {"mouse", "stylus", "haply", "scripted"}) {
    TrialResult r = Row(d, 4);
    r.device = d;
    ASSERT_FALSE(AppendResult(file.str(), r).has_value());
  }
  ResultsFile rf;
  ASSERT_FALSE(ReadResults(file.str(), &rf).has_value());
  ASSERT_EQ(rf.rows.size(), 4u);
  EXPECT_TRUE(rf.problems.empty());
  TrialResult want = Row("haply", 4);
  want.device = "haply";
  ExpectSame(rf.rows[2], want);

  const std::string v1_columns =
      "timestamp,participant,scene,case,mechanism,device,force_feedback,behaviour,reached,time_s,index_min,"
      "index_max,path_length_m,force_max_n";
  std::string v1_row = FormatResultRow(want);
  for (int k = 0; k < 6; ++k) v1_row.resize(v1_row.rfind(','));
  ASSERT_FALSE(ParseResults(v1_columns + "\n" + v1_row + "\n", "v1.csv", &rf).has_value());
  ASSERT_EQ(rf.rows.size(), 1u);
  EXPECT_EQ(rf.rows[0].device, "haply");

  TrialResult other = Row("p", 4);
  other.device = "Haply2";
  ASSERT_FALSE(
      ParseResults(ResultsHeader() + "\n" + FormatResultRow(want) + "\n" + FormatResultRow(other) + "\n", "r.csv", &rf)
          .has_value());
  ASSERT_EQ(rf.rows.size(), 1u);
  ASSERT_EQ(rf.problems.size(), 1u);
  EXPECT_EQ(rf.problems[0], "r.csv:4: device must be mouse, scripted, stylus or haply (got 'Haply2'), dropped");
}

TEST(ResultsTest, NewerSchemaIsRefused) {
  test::TempPath file("v9.csv");
  test::WriteFile(file.str(), "#kinhaptics-results schema=9\nsomething,else\n1,2\n");
  ResultsFile rf;
  const auto e = ReadResults(file.str(), &rf);
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->find("results schema 9 is newer than this kinhaptics reads (up to 3)"), std::string::npos) << *e;
  EXPECT_TRUE(AppendResult(file.str(), Row("a", 1)).has_value());
  EXPECT_EQ(test::ReadFile(file.str()), "#kinhaptics-results schema=9\nsomething,else\n1,2\n");
  test::WriteFile(file.str(), "#kinhaptics-results schema=x\n");
  const auto bad = ReadResults(file.str(), &rf);
  ASSERT_TRUE(bad.has_value());
  EXPECT_NE(bad->find("schema line"), std::string::npos) << *bad;
}

// Every line of a file ends in `eol`.
bool AllLinesEndIn(const std::string& text, const std::string& eol) {
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) return false;
    if (eol == "\r\n" ? (nl == 0 || text[nl - 1] != '\r') : (nl > 0 && text[nl - 1] == '\r')) return false;
    pos = nl + 1;
  }
  return true;
}

std::string Crlf(const std::string& text) {
  std::string out;
  for (char ch : text) {
    if (ch == '\n') out += '\r';
    out += ch;
  }
  return out;
}

// A results file edited on Windows (CRLF on every line) or saved with a BOM reads in `report`, so appending
// takes it too: the new row keeps the file's line ends, and every row before it is still counted.
TEST(ResultsTest, AppendsToCrlfAndBomFilesKeepingTheirLineEnds) {
  const std::string lf =
      ResultsHeader() + "\n" + FormatResultRow(Row("a", 1)) + "\n" + FormatResultRow(Row("b", 2)) + "\n";
  const struct {
    const char* what;
    std::string content;
    const char* eol;
  } cases[] = {
      {"crlf", Crlf(lf), "\r\n"}, {"bom", "\xEF\xBB\xBF" + lf, "\n"}, {"bom crlf", "\xEF\xBB\xBF" + Crlf(lf), "\r\n"}};
  for (const auto& c : cases) {
    const test::TempPath file("eol.csv");
    test::WriteFile(file.str(), c.content);
    ResultsFile before;
    ASSERT_FALSE(ReadResults(file.str(), &before).has_value()) << c.what;
    ASSERT_EQ(before.rows.size(), 2u) << c.what;
    EXPECT_FALSE(CheckResultsFile(file.str()).has_value()) << c.what;
    EXPECT_TRUE(IsResultsFile(file.str())) << c.what;
    const auto e = AppendResult(file.str(), Row("c", 3));
    ASSERT_FALSE(e.has_value()) << c.what << ": " << *e;
    const std::string text = test::ReadFile(file.str());
    EXPECT_EQ(text.rfind(c.content, 0), 0u) << c.what << ": what was there is untouched";
    EXPECT_TRUE(AllLinesEndIn(text.substr(c.content.size()), c.eol)) << c.what;
    ResultsFile after;
    ASSERT_FALSE(ReadResults(file.str(), &after).has_value()) << c.what;
    ASSERT_EQ(after.rows.size(), 3u) << c.what;
    EXPECT_EQ(after.skipped, 0) << c.what;
    ExpectSame(after.rows[2], Row("c", 3));
  }
}

// A whole last row without its newline (an editor dropped it) is completed, not marked cut: report counts it
// before the append and after it, with the new row.
TEST(ResultsTest, AppendAfterACompleteRowWithoutNewlineCompletesIt) {
  for (const bool crlf : {false, true}) {
    std::string text = ResultsHeader() + "\n";
    for (int i = 0; i < 11; ++i) text += FormatResultRow(Row("p" + std::to_string(i), 1.0 + i)) + "\n";
    if (crlf) text = Crlf(text);
    text.resize(text.size() - (crlf ? 2 : 1));
    const test::TempPath file("nofinal.csv");
    test::WriteFile(file.str(), text);
    ResultsFile before;
    ASSERT_FALSE(ReadResults(file.str(), &before).has_value());
    EXPECT_EQ(before.rows.size(), 11u);
    ASSERT_EQ(before.notes.size(), 1u);  // kept, and named as possibly cut (TornLastFigure)
    EXPECT_NE(before.notes[0].find(":13: the last row has no line end: kept"), std::string::npos) << before.notes[0];
    ASSERT_FALSE(AppendResult(file.str(), Row("new", 20)).has_value());
    ResultsFile after;
    ASSERT_FALSE(ReadResults(file.str(), &after).has_value());
    EXPECT_EQ(after.rows.size(), 12u) << test::ReadFile(file.str());
    EXPECT_EQ(after.skipped, 0);
    EXPECT_TRUE(after.notes.empty()) << after.notes.front();
    EXPECT_EQ(after.rows[10].participant, "p10");
    EXPECT_EQ(after.rows[11].participant, "new");
    EXPECT_TRUE(AllLinesEndIn(test::ReadFile(file.str()).substr(text.size()), crlf ? "\r\n" : "\n"));
  }
}

// A crash that cut the last row inside its last figure, after a digit (0.123456 -> 0.12, no line end), leaves
// a row no check can tell from a whole one: it is kept, and the reader names it as possibly cut.
TEST(ResultsTest, TornLastFigureIsKeptAndNamedAsPossiblyCut) {
  TrialResult r = Row("torn", 2);
  r.felt_scale = 0.123456;  // friction_scale, the last column
  std::string row = FormatResultRow(r);
  const std::size_t at = row.rfind("0.123456");
  ASSERT_NE(at, std::string::npos) << row;
  ASSERT_EQ(at + 8, row.size()) << "friction_scale is no longer the last column: " << row;
  row.resize(at + 4);  // "0.12"
  const std::string text = ResultsHeader() + "\n" + FormatResultRow(Row("whole", 1)) + "\n" + row;
  ResultsFile rf;
  ASSERT_FALSE(ParseResults(text, "torn.csv", &rf).has_value());
  ASSERT_EQ(rf.rows.size(), 2u);
  EXPECT_EQ(rf.rows[1].felt_scale, 0.12);
  ASSERT_EQ(rf.notes.size(), 1u);
  EXPECT_NE(rf.notes[0].find("torn.csv:4: the last row has no line end: kept, but its last figure may have been cut"),
            std::string::npos)
      << rf.notes[0];
  // With its line end, the same row is an ordinary one.
  ResultsFile whole;
  ASSERT_FALSE(ParseResults(text + "\n", "torn.csv", &whole).has_value());
  EXPECT_EQ(whole.rows.size(), 2u);
  EXPECT_TRUE(whole.notes.empty());
}

// Whatever a trial measures, its row reads back: figures far beyond an ordinary trial (a stiff coupler's
// 1.4e8 N) as themselves, a figure that was not finite as an empty cell, kept and named.
TEST(ResultsTest, EveryFigureARowCanHoldReadsBack) {
  const test::TempPath file("figures.csv");
  TrialResult big = Row("big", 2);
  big.force_error_max_n = 1.4e8;
  big.force_max_n = 1e300;
  big.path_length_m = 5e7;
  big.obstacle_penetration_max_m = 2e6;
  TrialResult inf = Row("inf", 3);
  inf.force_error_max_n = std::numeric_limits<double>::infinity();
  inf.force_max_n = std::numeric_limits<double>::quiet_NaN();
  ASSERT_FALSE(AppendResult(file.str(), big).has_value());
  ASSERT_FALSE(AppendResult(file.str(), inf).has_value());
  ResultsFile rf;
  ASSERT_FALSE(ReadResults(file.str(), &rf).has_value());
  ASSERT_EQ(rf.rows.size(), 2u) << (rf.problems.empty() ? "" : rf.problems[0]);
  EXPECT_EQ(rf.skipped, 0);
  EXPECT_EQ(rf.rows[0].force_error_max_n, 1.4e8);
  EXPECT_EQ(rf.rows[0].force_max_n, 1e300);
  EXPECT_TRUE(std::isnan(rf.rows[1].force_error_max_n));
  EXPECT_TRUE(std::isnan(rf.rows[1].force_max_n));
  ASSERT_EQ(rf.notes.size(), 1u);
  EXPECT_EQ(rf.notes[0], file.str() +
                             ":4: force_max_n, force_error_max_n not measured (not finite in the trial, "
                             "written empty), the row kept");
  // The shortest form that reads back: 0.05 is written as 0.05.
  TrialResult r = Row("short", 0.05);
  EXPECT_NE(FormatResultRow(r).find(",0.05,"), std::string::npos) << FormatResultRow(r);
}

// A row whose timestamp is not a time on the calendar, or whose mechanism or behaviour the program does not
// know, is named and dropped: it would otherwise pass --since or become a group of its own.
TEST(ResultsTest, RowsWithInvalidTimestampMechanismOrBehaviourAreNamed) {
  const auto with = [](const char* timestamp, const char* mechanism, const char* behaviour) {
    TrialResult r = Row("p", 4);
    r.timestamp = timestamp;
    r.mechanism = mechanism;
    r.behaviour = behaviour;
    return FormatResultRow(r) + "\n";
  };
  const std::string text =
      ResultsHeader() + "\n" + with("2026-12-13T10:00:00Z", "serial", "kinematic") +
      with("yesterday", "serial", "kinematic") + with("2026-13-45T99:99:99Z", "serial", "kinematic") +
      with("2026-02-30T10:00:00Z", "serial", "kinematic") + with("2026-12-13T10:00:00Z", "delta", "kinematic") +
      with("2026-12-13T10:00:00Z", "fivebar", "Dynamic") + with("2028-02-29T23:59:59Z", "fivebar", "dynamic");
  ResultsFile rf;
  ASSERT_FALSE(ParseResults(text, "t.csv", &rf).has_value());
  EXPECT_EQ(rf.rows.size(), 2u);
  ASSERT_EQ(rf.problems.size(), 5u);
  EXPECT_EQ(rf.problems[0], "t.csv:4: timestamp must be a UTC time YYYY-MM-DDTHH:MM:SSZ (got 'yesterday'), dropped");
  EXPECT_EQ(rf.problems[1],
            "t.csv:5: timestamp must be a UTC time YYYY-MM-DDTHH:MM:SSZ (got '2026-13-45T99:99:99Z'), dropped");
  EXPECT_EQ(rf.problems[2],
            "t.csv:6: timestamp must be a UTC time YYYY-MM-DDTHH:MM:SSZ (got '2026-02-30T10:00:00Z'), dropped");
  EXPECT_EQ(rf.problems[3], "t.csv:7: mechanism must be serial or fivebar (got 'delta'), dropped");
  EXPECT_EQ(rf.problems[4], "t.csv:8: behaviour must be kinematic or dynamic (got 'Dynamic'), dropped");
}

TEST(ResultsTest, UtcTimestampsAreCalendarTimes) {
  EXPECT_TRUE(IsUtcTimestamp("2026-12-13T10:53:14Z"));
  EXPECT_TRUE(IsUtcTimestamp("2024-02-29T00:00:00Z"));
  EXPECT_TRUE(IsUtcTimestamp("2000-02-29T23:59:59Z"));
  EXPECT_FALSE(IsUtcTimestamp("1900-02-29T00:00:00Z"));
  EXPECT_FALSE(IsUtcTimestamp("2026-02-30T00:00:00Z"));
  EXPECT_FALSE(IsUtcTimestamp("2026-04-31T00:00:00Z"));
  EXPECT_FALSE(IsUtcTimestamp("2026-01-01T25:00:00Z"));
  EXPECT_FALSE(IsUtcTimestamp("2026-01-01T23:60:00Z"));
  EXPECT_FALSE(IsUtcTimestamp("9999-99-99T00:00:00Z"));
  EXPECT_FALSE(IsUtcTimestamp("2026-01-01"));
  EXPECT_TRUE(IsUtcTimestamp("2026-01-01", true));
  EXPECT_FALSE(IsUtcTimestamp("2026-02-30", true));
  EXPECT_FALSE(IsUtcTimestamp("9999-99-99", true));
  EXPECT_TRUE(IsUtcTimestamp(UtcTimestamp()));
}

// A results path that cannot take a row is refused before the trial (as AppendResult would fail after it).
TEST(ResultsTest, CheckResultsFileRefusesWhatCannotBeWritten) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes read-only files and folders";
  const test::TempPath dir("ro_dir"), file("ro.csv");
  std::filesystem::create_directory(dir.str());
  test::WriteFile(file.str(), ResultsHeader() + "\n");
  ::chmod(file.str().c_str(), 0444);
  ::chmod(dir.str().c_str(), 0555);
  EXPECT_TRUE(CheckResultsFile(file.str()).has_value());
  EXPECT_TRUE(CheckResultsFile(dir.str() + "/new.csv").has_value());
  ::chmod(dir.str().c_str(), 0755);
  ::chmod(file.str().c_str(), 0644);
}
}  // namespace
}  // namespace kinhaptics::evaluation
