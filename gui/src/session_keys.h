#pragma once
// The keys that `set` (scripts, App::SetParameter) takes beyond the parameter table's: the GUI session's own
// settings, which no scene file holds. Spelled here only; the parameter table (scenes/params.h) spells the rest.
#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace kinhaptics::gui {

enum class SessionKey {
  kResults,         ///< evaluation.results PATH: the results file trials are appended to
  kParticipant,     ///< evaluation.participant ID
  kStylus,          ///< device.stylus serial | fivebar | reconnect
  kSerialCompare,   ///< serial.compare on | off: the ghost of the other behaviour
  kFiveBarCompare,  ///< fivebar.compare on | off
  kPosture,         ///< serial.posture 1 | -1: the posture radio
  kWorkingMode,     ///< fivebar.working_mode S1,S2: the working-mode radio
  kAssemblyMode,    ///< fivebar.assembly_mode 1 | -1: the assembly-mode radio
};

inline constexpr std::array<std::pair<SessionKey, std::string_view>, 8> kSessionKeys{{
    {SessionKey::kResults, "evaluation.results"},
    {SessionKey::kParticipant, "evaluation.participant"},
    {SessionKey::kStylus, "device.stylus"},
    {SessionKey::kSerialCompare, "serial.compare"},
    {SessionKey::kFiveBarCompare, "fivebar.compare"},
    {SessionKey::kPosture, "serial.posture"},
    {SessionKey::kWorkingMode, "fivebar.working_mode"},
    {SessionKey::kAssemblyMode, "fivebar.assembly_mode"},
}};

inline std::optional<SessionKey> ParseSessionKey(std::string_view key) {
  for (const auto& [k, name] : kSessionKeys) {
    if (name == key) return k;
  }
  return std::nullopt;
}

/// "evaluation.results, evaluation.participant, ..., fivebar.assembly_mode": for the messages that list them.
inline std::string SessionKeyList() {
  std::string out;
  for (const auto& [k, name] : kSessionKeys) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

}  // namespace kinhaptics::gui
