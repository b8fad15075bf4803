#pragma once
/// Text typed by a person (CLI flags, GUI script lines, parameter values) and text written for one (CSV cells):
/// the one number parser (std::from_chars: locale-free, and the shortest text that reads back as a double reads
/// back as that double), the one list splitter and the one CSV quoting.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace kinhaptics::text {

/// text as a finite double; surrounding spaces and one leading '+' are allowed. On failure *why says what is
/// wrong, quoting the text as given: "'abc' is not a number", "'1e400' is too large for a double (at most
/// about 1.8e308)", "'1e-320' is too close to zero for a double (a non-zero value needs |v| >= 2.2e-308)",
/// "'nan' is not a finite number".
std::optional<double> ParseNumberText(std::string_view text, std::string* why);
/// A number a program wrote (a CSV cell): exactly the text of a finite double, no spaces, any magnitude
/// (subnormals too: the shortest text of every double reads back); nullopt otherwise.
std::optional<double> ParseNumberCell(std::string_view text);
/// text, exactly digits with an optional leading '-', as a whole number in [INT_MIN, INT_MAX]; nullopt
/// otherwise.
std::optional<int> ParseWholeNumber(std::string_view text);

/// v rounded to `digits` significant decimal digits (a computed bound said as a person would write it:
/// 1e7 ticks x 1e-5 s is 100, not 100.00000000000001).
double RoundSignificant(double v, int digits);

/// The comma-separated parts of a list as typed ("0.2,0.15", "a, b"): one part per comma plus one, each as
/// typed (an empty text is one empty part). The parts point into text.
std::vector<std::string_view> SplitList(std::string_view text);
/// Every part of a list (SplitList) as a number (ParseNumberText); nullopt and *why (the first bad part's
/// reason) when one is not.
std::optional<std::vector<double>> ParseNumberList(std::string_view text, std::string* why);

/// One CSV cell of text: quoted (quotes doubled) when it holds a comma or a quote; a line break becomes a
/// space, so that one row is one line and a damaged row never takes the rows after it down with it.
std::string CsvField(std::string_view text);

}  // namespace kinhaptics::text
