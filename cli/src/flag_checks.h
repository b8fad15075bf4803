#pragma once
// Private to cli/: the checks of single flag values that CLI11 runs (Option::check), in one place so that the
// fuzz target feeds them what a user could type. Each returns "" when the text is accepted, else the message
// after "FLAG: ", which quotes the text as given. Builds without Eigen (fuzz/).
#include <string>

namespace kinhaptics::cli {

/// Longest simulated run a flag may ask for [s] (scenes::kMaxRunTimeout; cli_run.cpp asserts they agree).
inline constexpr double kMaxFlagSeconds = 1e6;
/// Most frames `gui --frames` renders before its screenshot.
inline constexpr int kMaxScreenshotFrames = 1000;

/// A run's time-out: seconds in (0, 1e6], e.g. "expected seconds in (0, 1e6], got 'nan'".
std::string SecondsCheck(const std::string& text);
/// `gui --frames`: a whole number from 1 to kMaxScreenshotFrames.
std::string FramesCheck(const std::string& text);
/// `gui --screenshot`: a path ending in .png (any case).
std::string ScreenshotCheck(const std::string& text);
/// `report --since`: a UTC date YYYY-MM-DD or time YYYY-MM-DDTHH:MM:SSZ on the calendar.
std::string SinceCheck(const std::string& text);
/// A path flag: anything but "" (an unset shell variable).
std::string PathCheck(const std::string& text);
/// A name flag (`--case`): anything but "".
std::string NameCheck(const std::string& text);
/// `gui --size`: "WxH" with 64 <= W <= 3840 and 64 <= H <= 2160; *w, *h set when accepted.
std::string SizeCheck(const std::string& text, int* w, int* h);

}  // namespace kinhaptics::cli
