// `kinhaptics map (serial|fivebar) --lengths ... [--joint-limits ...] --layer (index|modes|aspects) [--mode M]
// [--index I] [--aspect K] [--box ...] --size N --out FILE.(png|svg|pdf)`: a figure of the workspace map, and a
// JSON summary on stdout.
#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <variant>
#include <vector>

#include "cli_params.h"
#include "cli_verbs.h"
#include "kinhaptics/figures/figure.h"
#include "kinhaptics/figures/map_image.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/linkage.h"
#include "kinhaptics/mechanisms/serial_arm.h"
#include "kinhaptics/mechanisms/workspace_map.h"
#include "kinhaptics/text/number_text.h"

namespace kinhaptics::cli {
using figures::FigureFormatName;
using figures::FigureFormatOf;
using figures::MapFigureSize;
using figures::MapImageOptions;
using figures::MapIndex;
using figures::MapLayer;
using figures::WriteMapFigure;
namespace {

namespace mech = kinhaptics::mechanisms;
using nlohmann::json;

struct MapArgs {
  std::string lengths, joint_limits, margin = "0.15", layer = "index", mode, index, box, out;
  int size = 256;
  int aspect = -1;
};

MapLayer ParseLayer(const std::string& s) {
  if (s == "index") return MapLayer::kIndex;
  if (s == "modes") return MapLayer::kModes;
  if (s == "aspects") return MapLayer::kAspects;
  throw CLI::ValidationError("--layer", "expected index, modes or aspects, got '" + s + "'");
}

// The index layer's indices of each mechanism by name (mechanisms::Index order), the first the default;
// "limit" is every mechanism's.
struct NamedIndex {
  const char* name;
  MapIndex index;
};
const std::vector<NamedIndex> kIndexNames[2] = {
    {{"j", MapIndex::kJ}}, {{"product", MapIndex::kProduct}, {"a", MapIndex::kA}, {"b", MapIndex::kB}}};
const char* const kIndexExpected[2] = {"j or limit", "a, b, product or limit"};
const char* const kIndexHelp[2] = {"Index layer's index: j or limit", "Index layer's index: a, b, product or limit"};
const char* const kModeHelp[2] = {"Posture +1 or -1; default: all", "Working mode S1,S2 (1,-1 or +-); default: all"};

MapIndex ParseIndex(const std::string& s, mech::MechanismKind kind) {
  const std::vector<NamedIndex>& names = kIndexNames[mech::Index(kind)];
  if (s.empty()) return names.front().index;
  if (s == "limit") return MapIndex::kLimit;
  for (const NamedIndex& n : names) {
    if (s == n.name) return n.index;
  }
  throw CLI::ValidationError("--index",
                             std::string("expected ") + kIndexExpected[mech::Index(kind)] + ", got '" + s + "'");
}

// Serial: "+1", "1", "-1", "+", "-". Five-bar: "S1,S2" with S = +1 / -1, or "++", "+-", "-+", "--".
int ParseMode(const std::string& s, mech::MechanismKind kind) {
  if (s.empty()) return -1;
  if (kind == mech::MechanismKind::kSerial) {
    if (s == "+1" || s == "1" || s == "+") return 0;
    if (s == "-1" || s == "-") return 1;
    throw CLI::ValidationError("--mode", "expected the posture +1 or -1, got '" + s + "'");
  }
  int s1 = 0, s2 = 0;
  if (s.size() == 2 && (s[0] == '+' || s[0] == '-') && (s[1] == '+' || s[1] == '-')) {
    s1 = s[0] == '+' ? 1 : -1;
    s2 = s[1] == '+' ? 1 : -1;
  } else {
    const auto v = ParseDoubleList(s, 2, "--mode");
    auto sign = [&](double x) {
      if (x == 1.0) return 1;
      if (x == -1.0) return -1;
      throw CLI::ValidationError("--mode", "expected the working mode S1,S2 with S = 1 or -1, got '" + s + "'");
    };
    s1 = sign(v[0]);
    s2 = sign(v[1]);
  }
  return mech::WorkingModeIndex({s1, s2});
}

int Render(const MapArgs& a, mech::MechanismKind kind) {
  // The linkage's parameters through the table's rows: "--joint-limits MIN1,MAX1,MIN2,MAX2" (both joints) or
  // "MIN1,MAX1" (joint 1 only, as the paper's Fig. 2).
  const LinkageFlagKeys keys = LinkageFlagKeysOf(kind);
  engine::SimulationParams p = ParamsWithLengths(kind, a.lengths);
  if (!a.joint_limits.empty()) SetRowsFromFlag("--joint-limits", keys.limits, a.joint_limits, p, 1);
  SetRowsFromFlag("--margin", keys.margin, a.margin, p);
  MapImageOptions opt;
  opt.layer = ParseLayer(a.layer);
  opt.index = ParseIndex(a.index, kind);
  opt.mode = ParseMode(a.mode, kind);
  if (a.size < 16 || a.size > 2048) {
    throw CLI::ValidationError("--size", "expected 16 <= N <= 2048 cells per side, got " + std::to_string(a.size));
  }
  if (auto e = figures::CheckFigurePath(a.out)) throw CLI::ValidationError("--out", *e);
  if (a.aspect < -1)
    throw CLI::ValidationError("--aspect", "expected an aspect number >= 0, got " + std::to_string(a.aspect));
  if (a.aspect >= 0 && opt.layer != MapLayer::kAspects) {
    throw CLI::ValidationError("--aspect", "only with --layer aspects, got --layer " + a.layer);
  }
  opt.aspect = a.aspect;
  std::optional<mech::MapBox> box;
  if (!a.box.empty()) {
    const auto b = ParseDoubleList(a.box, 4, "--box");
    box = mech::MapBox{{b[0], b[1]}, {b[2], b[3]}};
  }

  mech::WorkspaceMap map;
  mech::MapBuilder builder;
  CheckLinkage(p.linkage);
  mech::Recompute(builder, p.linkage, box.value_or(mech::DefaultBox(p.linkage)), a.size, a.size, &map);
  if (opt.aspect >= static_cast<int>(map.aspects.size())) {
    throw CLI::ValidationError("--aspect", "expected an aspect number below " + std::to_string(map.aspects.size()) +
                                               " (the map's aspects), got " + std::to_string(opt.aspect));
  }
  opt.title = figures::MapTitle(p.linkage);

  MapFigureSize fig_size;
  if (auto e = WriteMapFigure(map, opt, a.out, &fig_size)) {
    std::cerr << "kinhaptics: " << *e << "\n";
    return kExitFailure;
  }
  json per_mode = json::array();
  for (int m = 0; m < static_cast<int>(map.modes.size()); ++m) per_mode.push_back(map.AspectCount(m));
  std::cout << json{{"mechanism", mech::ToString(kind)},
                    {"out", a.out},
                    {"format", FigureFormatName(*FigureFormatOf(a.out))},
                    {"width", fig_size.width},
                    {"height", fig_size.height},
                    {"cells", a.size},
                    {"aspects", map.aspects.size()},
                    {"aspects_per_mode", per_mode},
                    {"curves", map.curves.size()}}
                   .dump()
            << "\n";
  return kExitOk;
}

// `map serial|fivebar`'s flags after --lengths.
void AddFlags(CLI::App* cmd, mech::MechanismKind kind, const std::shared_ptr<MapArgs>& args, VerbRun& run) {
  const LinkageFlagKeys keys = LinkageFlagKeysOf(kind);
  cmd->add_option("--joint-limits", args->joint_limits,
                  KeysHelp("MIN1,MAX1,MIN2,MAX2 [rad] (or MIN1,MAX1: joint 1 only); default: no limits", keys.limits));
  cmd->add_option("--margin", args->margin, KeysHelp("Joint-limit index margin w [rad]", keys.margin))
      ->capture_default_str();
  cmd->add_option("--layer", args->layer, "index, modes or aspects")->required();
  cmd->add_option("--mode", args->mode, kModeHelp[mech::Index(kind)])->check([](const std::string& text) {
    return text.empty() ? std::string("expected a mode, got ''") : std::string();
  });
  cmd->add_option("--index", args->index, kIndexHelp[mech::Index(kind)]);
  cmd->add_option("--aspect", args->aspect, "Aspects layer: tint only this aspect (0, 1, ...; the JSON's order)")
      ->check([](const std::string& text) {
        const std::optional<int> v = text::ParseWholeNumber(text);
        return v && *v >= 0 ? std::string() : "expected an aspect number >= 0, got '" + text + "'";
      });
  cmd->add_option("--box", args->box, "XMIN,YMIN,XMAX,YMAX [m]; default: covers the workspace");
  cmd->add_option("--size", args->size, "Cells per side N (16..2048), one pixel (PNG) or point (SVG, PDF) each")
      ->required();
  cmd->add_option("--out", args->out, "Output figure: .png, .svg or .pdf")->required();
  cmd->callback([&run, args, kind] { run = [args, kind] { return Render(*args, kind); }; });
}

}  // namespace

void AddMapVerb(CLI::App& app, VerbRun& run) {
  AddMechanismVerb<MapArgs>(
      app, "map", "Picture of the workspace: index, modes or aspects, with the singular curves",
      {"Serial RR arm: postures +1 / -1", "Five-bar: working modes (+,+), (+,-), (-,+), (-,-)"},
      [&run](CLI::App* cmd, mech::MechanismKind kind, const auto& args) { AddFlags(cmd, kind, args, run); });
}

}  // namespace kinhaptics::cli
