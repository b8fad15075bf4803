// Scene files: TOML (toml++) -> Scene, with one-line errors naming file, line, column, field and value. The
// schema: which keys each section holds, their checks, and the checks of a case against its linkage; the
// typed reading of a table is toml_reader.cpp's.
#include "kinhaptics/scenes/scene.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"
#include "kinhaptics/scenes/params.h"
#include "kinhaptics/text/input_file.h"
#include "kinhaptics/text/number_text.h"
#include "toml_reader.h"

namespace kinhaptics::scenes {
using text::kMaxSceneFileBytes;
using text::ReadInputFile;
using text::RoundSignificant;
namespace {

namespace mech = kinhaptics::mechanisms;
using engine::MechanismKind;
using internal::NodeText;
using internal::TableReader;

// v to 12 significant digits: a computed bound (1e7 ticks x 1e-5 s is 100, not 100.00000000000001).
double Rounded(double v) { return RoundSignificant(v, 12); }

// The shortest text that reads back as v: a value is echoed as it was typed (0.05, not 0.050000000000000003).
std::string Num(double v) {
  char buf[32];
  // Whole numbers as integers (4000000, not 4e+06), the rest in their shortest round-trip form.
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    const auto r = std::to_chars(buf, buf + sizeof(buf), static_cast<long long>(v));
    return std::string(buf, r.ptr);
  }
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

mech::JointLimit ReadLimit(TableReader& r, std::string_view key) {
  mech::JointLimit lim;
  auto v = r.Numbers<2>(key, "[rad] as [min, max]");
  if (!v) return lim;
  lim.enabled = true;
  lim.min = (*v)[0];
  lim.max = (*v)[1];
  if (mech::ValidateJointLimit(lim)) {
    r.FailKey(key, "needs min < max and max - min <= 2 pi [rad]");
  }
  return lim;
}

mech::WorkingMode ReadWorkingMode(TableReader& r, std::string_view key, mech::WorkingMode def) {
  const toml::array* a = r.Array(key);
  if (a == nullptr) return def;
  if (a->size() != 2) r.FailKey(key, "expected [s1, s2] with each +1 or -1");
  return {r.AsSign(*a->get(0), r.Field(key) + "[0]"), r.AsSign(*a->get(1), r.Field(key) + "[1]")};
}

void ReadMasses(TableReader& r, const ParamRow& row, engine::SimulationParams& p) {
  const std::string_view key = ParamName(row);
  const toml::array* a = r.Array(key);
  if (a == nullptr) return;
  const auto n_links = static_cast<std::size_t>(ParamCount(row));
  if (a->size() != n_links) r.FailKey(key, "expected " + std::to_string(n_links) + " link masses [kg]");
  for (std::size_t i = 0; i < n_links; ++i) {
    const std::string field = r.Field(key) + "[" + std::to_string(i) + "]";
    const double m = r.AsNumber(*a->get(i), field, "[kg]");
    if (!(m > 0.0)) r.Fail(*a->get(i), field, "must be > 0 [kg]", NodeText(*a->get(i)));
    NumberOf(row, p, static_cast<int>(i)) = m;
  }
}

// One row of the parameter table (params.h) from r's table, which is the row's section; absent: unchanged.
void ReadRow(TableReader& r, const ParamRow& row, engine::SimulationParams& p) {
  const std::string_view key = ParamName(row);
  std::string unit = "[";
  unit += row.unit;
  unit += "]";
  switch (row.check) {
    case ParamCheck::kPositive:
      NumberOf(row, p) = r.Positive(key, NumberOf(row, p), unit);
      break;
    case ParamCheck::kNonNegative:
      NumberOf(row, p) = r.NonNegative(key, NumberOf(row, p), unit);
      break;
    case ParamCheck::kStep:
      NumberOf(row, p) = r.Positive(key, NumberOf(row, p), unit);
      if (NumberOf(row, p) > 0.01) r.FailKey(key, "must be <= 0.01 [s] (the servo loop runs at 1 kHz)");
      break;
    case ParamCheck::kDefiner:
      NumberOf(row, p) = r.Number(key, NumberOf(row, p), "(definer, 0..1)");
      break;
    case ParamCheck::kLimits:
      LimitOf(row, p) = ReadLimit(r, key);
      break;
    case ParamCheck::kMasses:
      ReadMasses(r, row, p);
      break;
    case ParamCheck::kChoice: {
      const std::string word = r.String(key, std::string(row.choices[static_cast<std::size_t>(ChoiceOf(row, p))]));
      if (!SetChoice(row, p, word)) r.FailKey(key, "expected " + std::string(row.range));
      break;
    }
  }
}

void ReadRows(TableReader& r, std::string_view section, engine::SimulationParams& p) {
  for (const ParamRow* row : ParamsIn(section)) ReadRow(r, *row, p);
}

void ReadSimulation(TableReader& r, engine::SimulationParams& p) {
  ReadRows(r, "simulation", p);
  if (const toml::table* t = r.SubTable("coupler")) {
    TableReader c = r.In(*t, r.Field("coupler"));
    ReadRows(c, "simulation.coupler", p);
    c.CheckUnknown();
  }
  if (const toml::table* t = r.SubTable("friction")) {
    TableReader f = r.In(*t, r.Field("friction"));
    ReadRows(f, "simulation.friction", p);
    // The law's one check (mechanisms::CheckFrictionLaw), said at the factor's key.
    if (const auto fault = mech::CheckFrictionLaw(p.friction)) {
      const auto name = [](mech::ParamId id) { return ParamName(*RowOf(id, -1, MechanismKind::kSerial)); };
      std::string rule(fault->rule);
      if (rule.rfind("needs", 0) == 0) {
        const std::string_view f1 = name(mech::ParamId::kFrictionF1), f2 = name(mech::ParamId::kFrictionF2);
        rule += " (" + std::string(f1) + " = " + Num(p.friction.f1) + ", " + std::string(f2) + " = " +
                Num(p.friction.f2) + ")";
        f.FailKey(t->contains(f2) ? f2 : f1, rule);
      }
      f.FailKey(name(fault->factor), rule);
    }
    f.CheckUnknown();
  }
  r.CheckUnknown();
}

// A name the GUI's scripts took before the table ([serial] K): refused naming the key that replaced it.
void RefuseRenamed(const TableReader& r) {
  for (const auto& [k, v] : r.table()) {
    if (auto e = RenamedKeyError(r.Field(k.str()))) r.FailKey(k.str(), *e);
  }
}

void ReadSerial(TableReader& r, MechanismSetup& s) {
  ReadRows(r, "serial", s.params);
  s.initial_mode.posture = r.Sign("posture", s.initial_mode.posture);
  if (auto e = mech::Validate(s.params.linkage)) r.FailTable(FaultText(*e, mech::Kind(s.params.linkage)));
  RefuseRenamed(r);
  r.CheckUnknown();
}

void ReadFiveBar(TableReader& r, MechanismSetup& s) {
  ReadRows(r, "fivebar", s.params);
  s.initial_mode.working = ReadWorkingMode(r, "working_mode", s.initial_mode.working);
  s.initial_mode.assembly = r.Sign("assembly_mode", s.initial_mode.assembly);
  if (auto e = mech::Validate(s.params.linkage)) r.FailTable(FaultText(*e, mech::Kind(s.params.linkage)));
  RefuseRenamed(r);
  r.CheckUnknown();
}

struct RunnerDefaults {
  double speed = 0.05;         // [m/s]
  double timeout = 20.0;       // [s]
  double catch_radius = 0.01;  // [m]
};

// Reads posture / working_mode / assembly_mode of a case or a mode change; keys of the other mechanism
// are errors. Returns true when any key was present.
bool ReadModeKeys(TableReader& r, MechanismKind kind, engine::Mode& mode) {
  bool any = false;
  if (kind == MechanismKind::kSerial) {
    for (const char* k : {"working_mode", "assembly_mode"}) {
      if (r.Get(k) != nullptr) r.FailKey(k, "is a five-bar key; this case's mechanism is \"serial\"");
    }
    any = r.table().contains("posture");
    mode.posture = r.Sign("posture", mode.posture);
  } else {
    if (r.Get("posture") != nullptr) r.FailKey("posture", "is a serial key; this case's mechanism is \"fivebar\"");
    any = r.table().contains("working_mode") || r.table().contains("assembly_mode");
    mode.working = ReadWorkingMode(r, "working_mode", mode.working);
    mode.assembly = r.Sign("assembly_mode", mode.assembly);
  }
  return any;
}

// The configuration putting E at p in mode, within the joint limits; false otherwise.
bool ReachableInMode(const MechanismSetup& s, const Eigen::Vector2d& p, const engine::Mode& mode) {
  return mech::ReachableInMode(s.params.linkage, p, mode);
}

bool ReachableInAnyMode(const MechanismSetup& s, const Eigen::Vector2d& p) {
  return mech::ReachableInAnyMode(s.params.linkage, p);
}

std::string PointText(const Eigen::Vector2d& p) { return "[" + Num(p.x()) + ", " + Num(p.y()) + "]"; }

StudyCase ReadCase(TableReader& r, const Scene& scene, const RunnerDefaults& rd) {
  StudyCase c;
  if (r.Get("name") == nullptr) r.FailTable("missing required key \"name\"");
  c.name = r.String("name", "");
  if (c.name.empty()) r.FailKey("name", "must not be empty");
  if (r.Get("mechanism") == nullptr) r.FailTable("missing required key \"mechanism\" (\"serial\" or \"fivebar\")");
  const std::string mech_key = r.String("mechanism", "");
  if (const auto kind = mech::ParseMechanismKind(mech_key)) {
    c.mechanism = *kind;
  } else {
    r.FailKey("mechanism", "expected \"serial\" or \"fivebar\"");
  }
  const std::string mech_name(mech::ShortName(c.mechanism));
  if (scene.FindCase(c.name, c.mechanism) != nullptr) {
    r.FailKey("name", "another case of this mechanism has the same name");
  }
  const MechanismSetup& setup = scene.Setup(c.mechanism);
  auto origin = r.Point("origin");
  if (!origin) r.FailTable("missing required key \"origin\" ([x, y] [m])");
  auto target = r.Point("target");
  if (!target) r.FailTable("missing required key \"target\" ([x, y] [m])");
  c.p_WOrigin = *origin;
  c.p_WTarget = *target;
  c.catch_radius = r.Positive("catch_radius", rd.catch_radius, "[m]");
  c.speed = r.InRange("speed", rd.speed, kMinHandSpeed, kMaxHandSpeed, "[m/s]");
  c.timeout = r.PositiveAtMost("timeout", rd.timeout, kMaxRunTimeout, "[s]");
  if (const toml::table* t = r.SubTable("hand")) {
    TableReader h = r.In(*t, r.Field("hand"));
    c.hand.stiffness = h.Positive("stiffness", c.hand.stiffness, "[N/m]");
    c.hand.damping = h.NonNegative("damping", c.hand.damping, "[N*s/m]");
    c.hand.max_lead = h.Positive("max_lead", c.hand.max_lead, "[m]");
    c.hand.mass = h.Positive("mass", c.hand.mass, "[kg]");
    h.CheckUnknown();
  }
  c.text = r.String("text", "");
  const std::string claim = r.String("claim", "none");
  if (claim == "none") {
    c.claim = 0;
  } else if (claim == "smooth") {
    c.claim = 1;
  } else if (claim == "close") {
    c.claim = 2;
  } else if (claim == "mode_change") {
    c.claim = 3;
  } else {
    r.FailKey("claim", "expected \"none\", \"smooth\", \"close\" or \"mode_change\"");
  }
  if (const toml::array* wps = r.Array("waypoints")) {
    for (std::size_t i = 0; i < wps->size(); ++i) {
      const toml::node& n = *wps->get(i);
      const std::string field = r.Field("waypoints") + "[" + std::to_string(i) + "]";
      auto a = n.as_array();
      if (a == nullptr) r.Fail(n, field, "expected a point [x, y] [m]", NodeText(n));
      const auto v = r.AsNumbers<2>(*a, field, "[m] as [x, y]");
      const Eigen::Vector2d p(v[0], v[1]);
      if (!ReachableInAnyMode(setup, p)) {
        r.Fail(n, field, "outside the workspace of the " + mech_name + " (no mode reaches it within the limits)",
               PointText(p));
      }
      c.waypoints.push_back(p);
    }
  }
  c.collide_links = r.Bool("collide_links", false);
  if (const toml::array* sp = r.Array("speeds")) {
    const std::size_t segments = c.waypoints.size() + 1;
    if (sp->size() != segments) {
      r.Fail(*sp, r.Field("speeds"),
             "expected one speed [m/s] per segment of the path (waypoints + 1 = " + std::to_string(segments) + ")",
             NodeText(*sp));
    }
    for (std::size_t i = 0; i < sp->size(); ++i) {
      const toml::node& n = *sp->get(i);
      const std::string field = r.Field("speeds") + "[" + std::to_string(i) + "]";
      const double v = r.AsNumber(n, field, "[m/s]");
      if (!(v >= kMinHandSpeed && v <= kMaxHandSpeed)) {
        std::ostringstream os;
        os << "must be in [" << kMinHandSpeed << ", " << kMaxHandSpeed << "] [m/s]";
        r.Fail(n, field, os.str(), NodeText(n));
      }
      c.segment_speeds.push_back(v);
    }
  }
  if (const toml::array* obs = r.Array("obstacles")) {
    if (obs->size() > static_cast<std::size_t>(engine::kMaxObstacles)) {
      r.Fail(*obs, r.Field("obstacles"), "at most " + std::to_string(engine::kMaxObstacles) + " obstacles per case",
             std::to_string(obs->size()));
    }
    for (std::size_t i = 0; i < obs->size(); ++i) {
      const toml::node& n = *obs->get(i);
      const std::string field = r.Field("obstacles") + "[" + std::to_string(i) + "]";
      auto t = n.as_table();
      if (t == nullptr) r.Fail(n, field, "expected a table {center = [x, y], radius = r} [m]", NodeText(n));
      TableReader o = r.In(*t, field);
      Obstacle ob;
      auto centre = o.Point("center");
      if (!centre) o.FailTable("missing required key \"center\" ([x, y] [m])");
      ob.p_WC = *centre;
      if (o.Get("radius") == nullptr) o.FailTable("missing required key \"radius\" [m]");
      ob.radius = o.Positive("radius", ob.radius, "[m]");
      o.CheckUnknown();
      for (const auto& [label, p] : {std::pair{"origin", c.p_WOrigin}, std::pair{"target", c.p_WTarget}}) {
        if ((p - ob.p_WC).norm() <= ob.radius) {
          o.FailTable(std::string("covers the case's ") + label + " " + PointText(p), NodeText(n));
        }
      }
      c.obstacles.push_back(ob);
    }
  }
  c.start_mode = setup.initial_mode;
  ReadModeKeys(r, c.mechanism, c.start_mode);
  if (const toml::table* t = r.SubTable("mode_change")) {
    TableReader m = r.In(*t, r.Field("mode_change"));
    ModeChange mc;
    mc.mode = c.start_mode;
    const double after = m.Number("after_waypoint", 0, "(waypoint number, 0 = the origin)");
    if (after != std::floor(after) || after < 0 || after > static_cast<double>(c.waypoints.size())) {
      m.FailKey("after_waypoint", "expected an integer from 0 (the origin) to the number of waypoints (" +
                                      std::to_string(c.waypoints.size()) + ")");
    }
    mc.after_waypoint = static_cast<int>(after);
    if (!ReadModeKeys(m, c.mechanism, mc.mode)) {
      m.FailTable(c.mechanism == MechanismKind::kSerial ? "needs \"posture\""
                                                        : "needs \"working_mode\" and/or \"assembly_mode\"");
    }
    if (mc.mode == c.start_mode)
      m.FailTable("the new mode equals the start mode (" + mech::ModeText(c.mechanism, mc.mode) + ")");
    const Eigen::Vector2d at = mc.after_waypoint == 0 ? c.p_WOrigin : c.waypoints[mc.after_waypoint - 1];
    if (!ReachableInMode(setup, at, mc.mode)) {
      m.FailTable("the point where the mode changes " + PointText(at) + " is not reachable in " +
                  mech::ModeText(c.mechanism, mc.mode) + " within the joint limits");
    }
    m.CheckUnknown();
    c.mode_change = mc;
  }
  if (!ReachableInMode(setup, c.p_WOrigin, c.start_mode)) {
    r.FailKey("origin", "not reachable by the " + mech_name + " in its start mode (" +
                            mech::ModeText(c.mechanism, c.start_mode) + ") within the joint limits");
  }
  if (!ReachableInAnyMode(setup, c.p_WTarget)) {
    r.FailKey("target", "outside the workspace of the " + mech_name + " (no mode reaches it within the limits)");
  }
  // A run ends at the latest a second after the hand's walk (origin, waypoints, target at `speed`), so that
  // walk bounds a run's work: a slow hand on a long path once made a valid scene run for many minutes.
  double walk_m = 0;
  double walk_s = 0;  // at the segments' own speeds when the case has them
  Eigen::Vector2d from = c.p_WOrigin;
  for (std::size_t i = 0; i <= c.waypoints.size(); ++i) {
    const Eigen::Vector2d& p = i < c.waypoints.size() ? c.waypoints[i] : c.p_WTarget;
    walk_m += (p - from).norm();
    walk_s += (p - from).norm() / (c.segment_speeds.empty() ? c.speed : c.segment_speeds[i]);
    from = p;
  }
  if (!c.segment_speeds.empty() && walk_s > kMaxHandWalkTime) {
    r.FailKey("speeds", "the path origin -> waypoints -> target is " + Num(walk_m) + " m: at these speeds that is " +
                            Num(walk_s) + " s, more than the " + Num(kMaxHandWalkTime) + " s a case may take");
  }
  if (c.segment_speeds.empty() && walk_m / c.speed > kMaxHandWalkTime) {
    r.FailKey("speed", "the path origin -> waypoints -> target is " + Num(walk_m) + " m: at " + Num(c.speed) +
                           " m/s that is " + Num(walk_m / c.speed) + " s, more than the " + Num(kMaxHandWalkTime) +
                           " s a case may take");
  }
  // The work of a run is ticks, walk / dt: a walk within the hour is still too long at a fine dt.
  const double dt = setup.params.dt;
  if (walk_s <= kMaxHandWalkTime && walk_s / dt > kMaxRunTicks) {
    r.FailKey(c.segment_speeds.empty() ? "speed" : "speeds",
              "the walk origin -> waypoints -> target takes " + Num(walk_s) + " s: at " +
                  std::string(KeyOf(mech::ParamId::kDt)) + " = " + Num(dt) + " s that is " +
                  Num(std::ceil(walk_s / dt)) + " ticks, more than the " + Num(kMaxRunTicks) +
                  " a run may take (walk at most " + Num(Rounded(kMaxRunTicks * dt)) + " s at this dt)");
  }
  // The scripted hand (mass m_h) is stepped by semi-implicit Euler at dt, held by its own spring and damper
  // (K_h, B_h), the coupler's (K_c, B_c) and the friction anchor's spring (K_f): stable while
  // dt^2 (K_h + K_c + K_f) + 2 dt (B_h + B_c) < 4 m_h (docs/CONVENTIONS.md names the symbols).
  {
    const auto& sp = setup.params;
    const double k = c.hand.stiffness + sp.coupler.stiffness + sp.friction_stiffness;
    const double b = c.hand.damping + sp.coupler.damping;
    const double m_min = (dt * dt * k + 2.0 * dt * b) / 4.0;
    if (!(c.hand.mass > m_min)) {
      const std::string why =
          "the scripted hand (mass m_h = " + Num(c.hand.mass) + " kg, held by K_h + K_c + K_f = " + Num(k) +
          " N/m: hand " + Num(c.hand.stiffness) + " + coupler " + Num(sp.coupler.stiffness) + " + friction anchor " +
          Num(sp.friction_stiffness) + ", B_h + B_c = " + Num(b) + " N*s/m) cannot be stepped stably at " +
          std::string(KeyOf(mech::ParamId::kDt)) + " = " + Num(dt) +
          " s: needs dt^2 (K_h + K_c + K_f) + 2 dt (B_h + B_c) < 4 m_h, m_h > " + Num(m_min) + " kg";
      r.FailTable(why);
    }
  }
  r.CheckUnknown();
  return c;
}

// Each mechanism's parameters as the engine will check them, for both mechanisms (not only the one that is
// run), at the key's FILE:LINE:COL: in the scene's behaviour, and the joint damping also in the dynamic one
// (a property of the links, which the GUI and `run --behaviour dynamic` switch to). A coupler too stiff for
// the dynamic behaviour stays allowed in a kinematic scene: the switch itself refuses it, with its reason.
void CheckStability(const toml::table& root, const Scene& scene, const std::string& name) {
  for (const MechanismSetup* setup : {&scene.serial, &scene.fivebar}) {
    engine::SimulationParams p = setup->params;
    std::optional<mech::ParamFault> e = engine::Validate(p);
    if (!e) {
      p.behaviour = engine::Behaviour::kDynamic;
      e = engine::Validate(p);
      if (e && e->id != mech::ParamId::kJointDamping) e.reset();
    }
    if (!e) continue;
    const FaultPlace place = PlaceOf(*e, engine::Kind(p));
    const std::string& key = place.key;
    std::string message = place.what;
    if (setup->params.behaviour != engine::Behaviour::kDynamic) message += " (in dynamic behaviour)";
    // The key's own node when the file sets it, else the nearest table that it does set.
    std::string path = key.substr(0, key.find('['));
    toml::node_view<const toml::node> at = toml::at_path(root, path);
    while (!at && path.find('.') != std::string::npos) {
      path.resize(path.rfind('.'));
      at = toml::at_path(root, path);
    }
    ParseError pe;
    pe.file = name;
    const toml::source_region where = at ? at.node()->source() : root.source();
    pe.line = static_cast<int>(where.begin.line);
    pe.column = static_cast<int>(where.begin.column);
    pe.field = key;
    pe.message = message;
    throw internal::ReadFailure{pe};
  }
}

Scene ParseOrThrow(std::string_view text, const std::string& name) {
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    ParseError pe;
    pe.file = name;
    pe.line = static_cast<int>(e.source().begin.line);
    pe.column = static_cast<int>(e.source().begin.column);
    pe.field = "syntax";
    pe.message = std::string(e.description());
    throw internal::ReadFailure{pe};
  }
  Scene scene;
  scene.path = name;
  scene.serial.params.linkage = mech::SerialArm{};
  scene.fivebar.params.linkage = mech::FiveBar{};
  TableReader top(name, root, "", &SceneKeys);
  if (const toml::table* t = top.SubTable("scene")) {
    TableReader r = top.In(*t, "scene");
    scene.title = r.String("title", "");
    scene.text = r.String("text", "");
    r.CheckUnknown();
  }
  engine::SimulationParams common;
  if (const toml::table* t = top.SubTable("simulation")) {
    TableReader r = top.In(*t, "simulation");
    ReadSimulation(r, common);
  }
  common.linkage = mech::SerialArm{};
  scene.serial.params = common;
  common.linkage = mech::FiveBar{};
  scene.fivebar.params = common;
  if (const toml::table* t = top.SubTable("serial")) {
    TableReader r = top.In(*t, "serial");
    ReadSerial(r, scene.serial);
    scene.serial.in_file = true;
  }
  if (const toml::table* t = top.SubTable("fivebar")) {
    TableReader r = top.In(*t, "fivebar");
    ReadFiveBar(r, scene.fivebar);
    scene.fivebar.in_file = true;
  }
  RunnerDefaults rd;
  if (const toml::table* t = top.SubTable("runner")) {
    TableReader r = top.In(*t, "runner");
    rd.speed = r.InRange("speed", rd.speed, kMinHandSpeed, kMaxHandSpeed, "[m/s]");
    rd.timeout = r.PositiveAtMost("timeout", rd.timeout, kMaxRunTimeout, "[s]");
    rd.catch_radius = r.Positive("catch_radius", rd.catch_radius, "[m]");
    r.CheckUnknown();
  }
  if (const toml::node* n = top.Get("case")) {
    auto cases = n->as_array();
    if (cases == nullptr) top.Fail(*n, "case", "expected an array of tables ([[case]])", NodeText(*n));
    for (std::size_t i = 0; i < cases->size(); ++i) {
      const toml::node& cn = *cases->get(i);
      const std::string field = "case[" + std::to_string(i) + "]";
      auto t = cn.as_table();
      if (t == nullptr) top.Fail(cn, field, "expected a table ([[case]])", NodeText(cn));
      TableReader r = top.In(*t, field);
      scene.cases.push_back(ReadCase(r, scene, rd));
    }
  }
  top.CheckUnknown();
  CheckStability(root, scene, name);
  return scene;
}

}  // namespace

namespace {

// Where a section's keys from the parameter table stand among its own keys (OwnKeys).
constexpr std::string_view kTableKeys = "*";

// The keys of a section that are not parameters (names, texts, modes, cases, the runner's defaults), with
// kTableKeys where the table's keys go; the order is that of the unknown-key error's "known keys here".
std::vector<std::string_view> OwnKeys(std::string_view section) {
  if (section.empty()) return {"scene", kTableKeys, "runner", "case"};
  if (section == "scene") return {"title", "text"};
  if (section == "serial") return {kTableKeys, "posture"};
  if (section == "fivebar") return {kTableKeys, "working_mode", "assembly_mode"};
  if (section == "runner") return {"speed", "timeout", "catch_radius"};
  if (section == "case") {
    return {"name",    "mechanism",    "origin",        "target",      "catch_radius", "speed",
            "timeout", "text",         "claim",         "waypoints",   "obstacles",    "collide_links",
            "posture", "working_mode", "assembly_mode", "mode_change", "speeds",       "hand"};
  }
  if (section == "case.hand") return {"stiffness", "damping", "max_lead", "mass"};
  if (section == "case.obstacles") return {"center", "radius"};
  if (section == "case.mode_change") return {"after_waypoint", "posture", "working_mode", "assembly_mode"};
  // simulation, simulation.coupler, simulation.friction: parameters only.
  return {kTableKeys};
}

// The keys one level below section in the table's keys, each once, in the table's order: a row's own name
// ("l1" in "serial") or the sub-table that holds it ("coupler" in "simulation", "simulation" at the top).
std::vector<std::string> TableKeysIn(std::string_view section) {
  std::vector<std::string> out;
  for (const ParamRow& row : ParamTable()) {
    std::string_view rest = row.key;
    if (!section.empty()) {
      if (rest.size() <= section.size() || rest.substr(0, section.size()) != section || rest[section.size()] != '.') {
        continue;
      }
      rest.remove_prefix(section.size() + 1);
    }
    const std::string key(rest.substr(0, rest.find('.')));
    if (std::find(out.begin(), out.end(), key) == out.end()) out.push_back(key);
  }
  return out;
}

}  // namespace

std::vector<std::string> SceneKeys(std::string_view section) {
  std::vector<std::string> keys;
  for (std::string_view k : OwnKeys(section)) {
    if (k == kTableKeys) {
      for (std::string& t : TableKeysIn(section)) keys.push_back(std::move(t));
    } else {
      keys.emplace_back(k);
    }
  }
  return keys;
}

const MechanismSetup& Scene::Setup(engine::MechanismKind k) const {
  return k == MechanismKind::kSerial ? serial : fivebar;
}

const StudyCase* Scene::FindCase(std::string_view name, engine::MechanismKind k) const {
  for (const auto& c : cases) {
    if (c.name == name && c.mechanism == k) return &c;
  }
  return nullptr;
}

const StudyCase* Scene::FindCase(std::string_view name) const {
  for (const auto& c : cases) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

std::string ParseError::ToString() const {
  std::string s = file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + field + ": " + message;
  if (!got.empty()) s += " (got " + got + ")";
  // One line, always: newlines inside values or toml++ messages become spaces.
  for (char& ch : s) {
    if (ch == '\n' || ch == '\r') ch = ' ';
  }
  return s;
}

SceneResult ParseScene(std::string_view text, const std::string& name) {
  try {
    return ParseOrThrow(text, name);
  } catch (const internal::ReadFailure& f) {
    return f.error;
  } catch (const std::exception& e) {
    ParseError pe;
    pe.file = name;
    pe.field = "file";
    pe.message = std::string("cannot be read: ") + e.what();
    return pe;
  }
}

SceneResult LoadScene(const std::string& path) {
  std::string text;
  if (auto why = ReadInputFile(path, "scene file", kMaxSceneFileBytes, &text)) {
    ParseError pe;
    pe.file = path;
    pe.field = "file";
    pe.message = *why;
    return pe;
  }
  return ParseScene(text, path);
}

Scene DefaultScene() {
  SceneResult r = ParseScene(DefaultSceneText(), "<default>");
  // The default scene is compiled in and tested (scene_test.cpp); a failure here is a programmer's bug.
  if (auto* e = std::get_if<ParseError>(&r)) {
    std::fprintf(stderr, "kinhaptics: built-in default scene is invalid: %s\n", e->ToString().c_str());
    std::abort();
  }
  return std::get<Scene>(std::move(r));
}

}  // namespace kinhaptics::scenes
