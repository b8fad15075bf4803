#pragma once
/// Numbers typed by a person (CLI flags, GUI script lines): one finite double, or why the text is not one.

#include <optional>
#include <string>

namespace kinhaptics::text {

/// text as a finite double; surrounding spaces are allowed. On failure *why says what is wrong, quoting the
/// text as given: "'abc' is not a number", "'1e400' is too large for a double (at most about 1.8e308)",
/// "'1e-320' is too close to zero for a double (a non-zero value needs |v| >= 2.2e-308)", "'nan' is not a
/// finite number".
std::optional<double> ParseNumberText(const std::string& text, std::string* why);

}  // namespace kinhaptics::text
