// Parser of the scripted-input format.
#include "script.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "kinhaptics/scenes/params.h"
#include "kinhaptics/text/input_file.h"
#include "kinhaptics/text/number_text.h"
#include "session_keys.h"

namespace kinhaptics::gui {
namespace {

[[noreturn]] void Fail(const std::string& name, int line, const std::string& what, const std::string& got) {
  throw std::invalid_argument(name + ":" + std::to_string(line) + ": " + what + " (got '" + got + "')");
}

double Number(const std::string& tok, const std::string& name, int line, const std::string& raw) {
  std::string why;
  const std::optional<double> v = text::ParseNumberText(tok, &why);
  if (!v) Fail(name, line, "expected a finite number: " + why, raw);
  return *v;
}

// A line's words: split at blanks, a "double-quoted word" kept whole (a path with a space: load "my
// scene.toml"; "" inside a quoted word is a quote); # outside quotes starts a comment. false: a quote is left
// open.
bool Words(const std::string& raw, std::vector<std::string>& tok) {
  std::size_t i = 0;
  while (i < raw.size()) {
    while (i < raw.size() && (raw[i] == ' ' || raw[i] == '\t' || raw[i] == '\r')) ++i;
    if (i == raw.size() || raw[i] == '#') break;
    std::string t;
    if (raw[i] == '"') {
      ++i;
      bool closed = false;
      while (i < raw.size()) {
        if (raw[i] == '"') {
          if (i + 1 < raw.size() && raw[i + 1] == '"') {
            t += '"';
            i += 2;
            continue;
          }
          ++i;
          closed = true;
          break;
        }
        t += raw[i++];
      }
      if (!closed) return false;
    } else {
      while (i < raw.size() && raw[i] != ' ' && raw[i] != '\t' && raw[i] != '\r') t += raw[i++];
    }
    tok.push_back(t);
  }
  return true;
}

// What a script may ask of wall time and frames: a script is a short demonstration, not a soak.
constexpr double kMaxStepSeconds = 60.0;     // one wait or move [s]
constexpr double kMaxScriptSeconds = 600.0;  // every wait and move together [s]
constexpr int kMaxScriptFrames = 10000;      // every `frames N` together

double Seconds(const std::string& tok, const std::string& name, int line, const std::string& raw, double* total) {
  const double v = Number(tok, name, line, raw);
  if (v < 0 || v > kMaxStepSeconds) Fail(name, line, "SECONDS must be in [0, 60]", raw);
  *total += v;
  if (*total > kMaxScriptSeconds) Fail(name, line, "the script's waits and moves add up to more than 600 s", raw);
  return v;
}

// The keys `set` takes: the parameter table's (with an index for a list) and the GUI's own.
bool KnownSetKey(const std::string& key) {
  return ParseSessionKey(key).has_value() || scenes::ParseParamKey(key).has_value();
}

// A `set` value against its row of the parameter table, before anything plays: its form (scenes::SetFromText,
// the table's own parser) and the range the row holds by itself (ParamCheck, as the scene loader checks a
// file's value). What depends on other parameters (f2 < f1, a five-bar that assembles, a damping stable at
// dt, a length's upper bound) is checked when the line plays, against the parameters then in force.
std::optional<std::string> SetValueProblem(const scenes::ParamRef& ref, const std::string& key,
                                           const std::string& value) {
  const scenes::ParamRow& row = *ref.row;
  engine::SimulationParams p;
  p.linkage = mechanisms::DefaultLinkage(scenes::ScopeKind(row.scope));
  if (auto e = scenes::SetFromText(row, ref.index, p, value)) return e;
  const auto out_of_range = [&] {
    return key + ": expected " + std::string(row.range) + " [" + std::string(row.unit) + "], got '" + value + "'";
  };
  switch (row.check) {
    case scenes::ParamCheck::kPositive:
      if (!(scenes::NumberOf(row, p) > 0.0)) return out_of_range();
      break;
    case scenes::ParamCheck::kNonNegative:
      if (!(scenes::NumberOf(row, p) >= 0.0)) return out_of_range();
      break;
    case scenes::ParamCheck::kStep: {
      const double dt = scenes::NumberOf(row, p);
      if (!(dt >= 1e-5 && dt <= 0.01)) return out_of_range();
      break;
    }
    case scenes::ParamCheck::kDefiner: {  // f1 in (0, 1], f2 in [0, 1) (below f1: when played)
      const double f = scenes::NumberOf(row, p);
      const bool upper = scenes::ParamName(row) == "f1";
      if (upper ? !(f > 0.0 && f <= 1.0) : !(f >= 0.0 && f < 1.0)) return out_of_range();
      break;
    }
    case scenes::ParamCheck::kLimits: {
      const mechanisms::JointLimit& lim = scenes::LimitOf(row, p);
      if (lim.enabled && !(lim.min < lim.max && lim.max - lim.min <= 2.0 * M_PI)) return out_of_range();
      break;
    }
    case scenes::ParamCheck::kMasses:
      for (int i = 0; i < scenes::ParamCount(row); ++i) {
        if ((ref.index < 0 || ref.index == i) && !(scenes::NumberOf(row, p, i) > 0.0)) return out_of_range();
      }
      break;
    case scenes::ParamCheck::kChoice:
      break;  // SetFromText took a word of the row's
  }
  return std::nullopt;
}

int Mechanism(const std::string& tok, const std::string& name, int line, const std::string& raw) {
  if (tok == "serial") return 0;
  if (tok == "fivebar") return 1;
  Fail(name, line, "expected mechanism serial or fivebar", raw);
}

}  // namespace

std::vector<ScriptStep> ParseScript(const std::string& text, const std::string& name) {
  std::vector<ScriptStep> steps;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  double seconds_total = 0;
  long frames_total = 0;
  while (std::getline(in, raw)) {
    ++line;
    std::vector<std::string> tok;
    if (!Words(raw, tok)) Fail(name, line, "a quote is not closed", raw);
    if (tok.empty()) continue;
    ScriptStep s;
    s.line = line;
    const std::string& verb = tok[0];
    auto need = [&](std::size_t lo, std::size_t hi, const char* usage) {
      if (tok.size() < lo || tok.size() > hi) Fail(name, line, std::string("usage: ") + usage, raw);
    };
    if (verb == "hover") {
      need(4, 4, "hover MECH X Y");
      s.verb = ScriptVerb::kHover;
      s.mechanism = Mechanism(tok[1], name, line, raw);
      s.p_W = {Number(tok[2], name, line, raw), Number(tok[3], name, line, raw)};
    } else if (verb == "catch") {
      need(2, 2, "catch MECH");
      s.verb = ScriptVerb::kCatch;
      s.mechanism = Mechanism(tok[1], name, line, raw);
    } else if (verb == "move") {
      need(5, 5, "move MECH X Y SECONDS");
      s.verb = ScriptVerb::kMove;
      s.mechanism = Mechanism(tok[1], name, line, raw);
      s.p_W = {Number(tok[2], name, line, raw), Number(tok[3], name, line, raw)};
      s.seconds = Seconds(tok[4], name, line, raw, &seconds_total);
    } else if (verb == "release") {
      need(1, 1, "release");
      s.verb = ScriptVerb::kRelease;
    } else if (verb == "wait") {
      need(2, 2, "wait SECONDS");
      s.verb = ScriptVerb::kWait;
      s.seconds = Seconds(tok[1], name, line, raw, &seconds_total);
    } else if (verb == "frames") {
      need(2, 2, "frames N");
      s.verb = ScriptVerb::kFrames;
      const double n = Number(tok[1], name, line, raw);
      if (n < 0 || n > kMaxScriptFrames || n != std::floor(n)) {
        Fail(name, line, "N must be a whole number in [0, 10000]", raw);
      }
      s.frames = static_cast<int>(n);
      frames_total += s.frames;
      if (frames_total > kMaxScriptFrames) Fail(name, line, "the script's frames add up to more than 10000", raw);
    } else if (verb == "key") {
      need(2, 2, "key r|t|c|l|n|h|z");
      s.verb = ScriptVerb::kKey;
      s.text = tok[1];
      if (s.text.size() != 1 || std::string("rtclnhz").find(s.text[0]) == std::string::npos) {
        Fail(name, line, "key must be r, t, c, l, n, h or z", raw);
      }
    } else if (verb == "rotate") {
      need(3, 3, "rotate DX DY");
      s.verb = ScriptVerb::kRotate;
      s.p_W = {Number(tok[1], name, line, raw), Number(tok[2], name, line, raw)};
    } else if (verb == "zoom") {
      need(2, 2, "zoom STEPS");
      s.verb = ScriptVerb::kZoom;
      s.zoom_steps = Number(tok[1], name, line, raw);
      if (std::abs(s.zoom_steps) > 100) Fail(name, line, "STEPS must be within -100..100", raw);
    } else if (verb == "case") {
      need(3, 3, "case MECH NAME");
      s.verb = ScriptVerb::kCase;
      s.mechanism = Mechanism(tok[1], name, line, raw);
      s.text = tok[2];
    } else if (verb == "mode") {
      need(3, 5, "mode MECH M1 [M2 [ASM]]");
      s.verb = ScriptVerb::kMode;
      s.mechanism = Mechanism(tok[1], name, line, raw);
      for (std::size_t i = 2; i < tok.size(); ++i) {
        const double v = Number(tok[i], name, line, raw);
        if (v != 1 && v != -1) Fail(name, line, "mode signs must be +1 or -1", raw);
        s.ints.push_back(static_cast<int>(v));
      }
      if (s.mechanism == 0 && s.ints.size() != 1) Fail(name, line, "serial mode takes one posture sign", raw);
      if (s.mechanism == 1 && s.ints.size() < 2) Fail(name, line, "fivebar mode takes two or three signs", raw);
    } else if (verb == "layer") {
      need(3, 3, "layer NAME on|off");
      s.verb = ScriptVerb::kLayer;
      s.text = tok[1];
      s.value = tok[2];
      if (s.value != "on" && s.value != "off") Fail(name, line, "expected on or off", raw);
      // The names App's SetLayer knows (gui/src/app.cpp).
      static const char* const kLayers[] = {"reachable", "index",     "singular",     "aspects",
                                            "limits",    "ghosts",    "legend",       "names",
                                            "cases",     "all_modes", "link_colours", "posture_ghost"};
      if (std::find(std::begin(kLayers), std::end(kLayers), s.text) == std::end(kLayers)) {
        Fail(name, line,
             "no layer '" + s.text +
                 "' (layers: reachable, index, singular, aspects, limits, ghosts, legend, names, cases, all_modes, "
                 "link_colours, posture_ghost)",
             raw);
      }
    } else if (verb == "panels") {
      need(2, 2, "panels open|tour|serial|fivebar|device|evaluation|view|friction");
      s.verb = ScriptVerb::kPanels;
      s.text = tok[1];
      if (s.text != "open" && s.text != "tour" && s.text != "serial" && s.text != "fivebar" && s.text != "device" &&
          s.text != "evaluation" && s.text != "view" && s.text != "friction") {
        Fail(name, line, "expected open, tour, serial, fivebar, device, evaluation, view or friction", raw);
      }
    } else if (verb == "load") {
      need(2, 2, "load FILE");
      s.verb = ScriptVerb::kLoad;
      s.text = tok[1];
    } else if (verb == "set") {
      need(3, 4, "set KEY VALUE [serial|fivebar]");
      s.verb = ScriptVerb::kSet;
      s.text = tok[1];
      s.value = tok[2];
      s.mechanism = tok.size() == 4 ? Mechanism(tok[3], name, line, raw) : -1;
      if (auto renamed = scenes::RenamedKeyError(s.text)) Fail(name, line, *renamed, raw);
      if (!KnownSetKey(s.text)) {
        Fail(name, line,
             "no parameter '" + s.text + "' (a scene key such as " +
                 std::string(scenes::RowOf(mechanisms::ParamId::kLength, 0, engine::MechanismKind::kSerial)->key) +
                 ", or one of the GUI's own: " + SessionKeyList() + ")",
             raw);
      }
      if (const auto ref = scenes::ParseParamKey(s.text)) {
        if (auto why = SetValueProblem(*ref, s.text, s.value)) Fail(name, line, *why, raw);
      }
    } else {
      Fail(name, line, "unknown command '" + verb + "'", raw);
    }
    steps.push_back(std::move(s));
  }
  return steps;
}

std::vector<ScriptStep> LoadScript(const std::string& path) {
  std::string text;
  if (auto why = text::ReadInputFile(path, "script file", text::kMaxScriptFileBytes, &text)) {
    throw std::invalid_argument(path.empty() ? "--script: " + *why : path + ": " + *why);
  }
  return ParseScript(text, path);
}

}  // namespace kinhaptics::gui
