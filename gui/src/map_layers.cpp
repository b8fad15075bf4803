// Map recompute (through mechanisms::MapBuilder) and painting of the layers.
#include "map_layers.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace kinhaptics::gui {
namespace {

namespace mech = kinhaptics::mechanisms;

bool Same(const MapLayerToggles& a, const MapLayerToggles& b) {
  return a.reachable == b.reachable && a.index == b.index && a.aspects == b.aspects && a.shown_mode == b.shown_mode;
}

const figures::LegendEntry& Entry(std::string_view key) {
  const figures::LegendEntry* e = figures::FindLegendEntry(key);
  assert(e != nullptr && "a key of figures::kLegendEntries");
  return *e;
}

std::uint8_t Byte(float v) { return static_cast<std::uint8_t>(std::clamp(v, 0.f, 1.f) * 255.f + 0.5f); }

}  // namespace

double MapLayers::CellDefiner(int mode, int k, mech::RenderingMode rendering) const {
  return mech::CellDefiner(map_, mode, k, rendering);
}

bool MapLayers::Update(const engine::SimulationParams& params, int cells, int mode, mech::RenderingMode rendering,
                       const MapLayerToggles& toggles, const Eigen::Vector2d& offset, PlaneImage* image) {
  bool recomputed = false;
  const bool changed = !valid_ || map_.nx != cells || !(linkage_ == params.linkage);
  if (changed) {
    // The box follows the geometry so that a longer link never runs off the map.
    try {
      mech::Recompute(builder_, params.linkage, mech::DefaultBox(params.linkage), cells, cells, &map_);
      linkage_ = params.linkage;
      valid_ = true;
    } catch (const std::invalid_argument&) {
      valid_ = false;  // the caller validated the params; keep the last image
      return false;
    }
    recomputed = true;
    dirty_ = true;
    ++recomputes_;
  }
  image->lo = offset + map_.box.min_W;
  image->hi = offset + map_.box.max_W;
  image->visible = valid_ && (toggles.reachable || toggles.index || toggles.aspects);
  if (dirty_ || painted_mode_ != mode || painted_rendering_ != rendering || !Same(painted_toggles_, toggles)) {
    Paint(mode, rendering, toggles, image);
    painted_mode_ = mode;
    painted_rendering_ = rendering;
    painted_toggles_ = toggles;
    dirty_ = false;
  }
  return recomputed;
}

void MapLayers::Paint(int mode, mech::RenderingMode rendering, const MapLayerToggles& toggles, PlaneImage* image) {
  const int n = map_.Cells();
  image->width = map_.nx;
  image->height = map_.ny;
  image->rgba.resize(static_cast<std::size_t>(n) * 4);
  const mech::ModeFields& f = map_.modes[static_cast<std::size_t>(mode)];
  constexpr float kUnionGrey = 0.42f;      // reachable in another mode only
  constexpr float kReachableTone = 0.55f;  // reachable, index layer off
  constexpr float kIndexAlpha = 0.80f;     // the colour map over the dark ground
  for (int k = 0; k < n; ++k) {
    float r = 0, g = 0, b = 0, a = 0;
    const std::size_t ks = static_cast<std::size_t>(k);
    if (f.reachable[ks]) {
      if (toggles.index) {
        const Rgba c = DefinerColour(CellDefiner(mode, k, rendering));
        r = c.r, g = c.g, b = c.b, a = kIndexAlpha;
      } else if (toggles.reachable || toggles.aspects) {
        r = g = b = kReachableTone, a = 0.7f;
      }
      if (toggles.aspects && f.aspect[ks] >= 0) {
        const Rgba t =
            FromLegend(figures::kAspectTints[static_cast<std::size_t>(f.aspect[ks]) % figures::kAspectTints.size()]);
        const float w = toggles.index ? 0.35f : 0.75f;
        r = (1 - w) * r + w * t.r, g = (1 - w) * g + w * t.g, b = (1 - w) * b + w * t.b;
        a = std::max(a, 0.8f);
      }
    } else if (toggles.reachable && map_.reachable_any[ks]) {
      r = g = b = kUnionGrey, a = 0.45f;
    }
    image->rgba[4 * ks + 0] = Byte(r);
    image->rgba[4 * ks + 1] = Byte(g);
    image->rgba[4 * ks + 2] = Byte(b);
    image->rgba[4 * ks + 3] = Byte(a);
  }
  ++image->version;
}

void MapLayers::AddCurves(Mesh& overlay, const MapLayerToggles& toggles, int mode, const Eigen::Vector2d& offset,
                          double width, double z) const {
  if (!valid_) return;
  static thread_local std::vector<Eigen::Vector2d> pts;
  for (const mech::Curve& c : map_.curves) {
    const bool singular_kind =
        c.kind == mech::CurveKind::kParallelSingularity || c.kind == mech::CurveKind::kSerialSingularity;
    if (c.mode != -1 && c.mode != mode) {
      // Fig. 7: the other modes' singular curves, thin, dashed and grey under the shown mode's.
      if (!(toggles.all_modes && toggles.singular && singular_kind)) continue;
      const figures::LegendRgb g{170, 170, 182};
      pts.clear();
      for (int i = c.begin; i < c.end; ++i) pts.push_back(offset + map_.curve_points[static_cast<std::size_t>(i)]);
      if (c.closed && !pts.empty()) pts.push_back(pts.front());
      overlay.AddRibbon(pts, 1.5 * width / 2, z - 0.0001, FromLegend(figures::kLegendOutline));
      overlay.AddRibbon(pts, 0.75 * width / 2, z - 0.00005, FromLegend(g), {}, 3 * width);
      continue;
    }
    // Colours and dashes from the legend (figures/legend.h), in units of the nominal 2 px `width`.
    const figures::LegendEntry* e = nullptr;
    switch (c.kind) {
      case mech::CurveKind::kParallelSingularity:
        if (toggles.singular) e = &Entry("parallel_singularity");
        break;
      case mech::CurveKind::kSerialSingularity:
        if (toggles.singular) e = &Entry("serial_singularity");
        break;
      case mech::CurveKind::kJointLimit:
        if (toggles.limits) e = &Entry("joint_limit");
        break;
      case mech::CurveKind::kReachBoundary:
        if (toggles.reachable) {
          pts.clear();
          for (int i = c.begin; i < c.end; ++i) pts.push_back(offset + map_.curve_points[static_cast<std::size_t>(i)]);
          if (c.closed && !pts.empty()) pts.push_back(pts.front());
          overlay.AddRibbon(pts, 0.6 * width, z, {0.75f, 0.75f, 0.78f, 1.f});
        }
        continue;
    }
    if (e == nullptr) continue;
    const double px = width / 2;  // [m] per nominal pixel
    const double w = e->width_px * px;
    const double dash = e->style == figures::LegendStyle::kDashedLine ? e->dash_on_px * px : 0;
    const Rgba col = FromLegend(e->colour);
    pts.clear();
    for (int i = c.begin; i < c.end; ++i) pts.push_back(offset + map_.curve_points[static_cast<std::size_t>(i)]);
    if (c.closed && !pts.empty()) pts.push_back(pts.front());
    // The outline first, just under the line, so that it reads over every map colour.
    overlay.AddRibbon(pts, w + 2 * px, z - 0.00005, FromLegend(figures::kLegendOutline));
    overlay.AddRibbon(pts, w, z, col, {}, dash);
  }
}

}  // namespace kinhaptics::gui
