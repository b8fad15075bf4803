// Workspace-map figures: cell colours per panel, then figure.h draws the cells as an image, the curves as
// vectors, axes in metres, the legend and the title.
#include "kinhaptics/figures/map_image.h"

#include <cairo.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <string>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "kinhaptics/figures/figure.h"

namespace kinhaptics::figures {
namespace {

namespace mech = kinhaptics::mechanisms;

// Tint brightness follows the index so that the singular curves show as dark valleys in the tints too.
Color Tint(const Color& c, double index) {
  const double f = 0.7 + 0.3 * std::sqrt(std::clamp(index, 0.0, 1.0));
  return {c.r * f, c.g * f, c.b * f};
}

std::string ModeName(mech::MechanismKind m, int mode) { return mech::ModeIndexText(m, mode); }

const char* IndexName(MapIndex index) {
  switch (index) {
    case MapIndex::kJ:
      return "index_j = |sin \u03b82|";
    case MapIndex::kA:
      return "index_a = |sin(\u03b84 \u2212 \u03b83)|";
    case MapIndex::kB:
      return "index_b = |sin(\u03b83 \u2212 \u03b81) sin(\u03b84 \u2212 \u03b82)|";
    case MapIndex::kProduct:
      return "index_a \u00d7 index_b";
    case MapIndex::kLimit:
      return "1 \u2212 joint-limit index";
  }
  return "";
}

struct CurveLook {
  LineStyle line;
  std::string label;
};

// The GUI's line for a legend entry (legend.h: colour, width, dashes), with its dark outline.
LineStyle LegendLine(std::string_view key) {
  const LegendEntry* e = FindLegendEntry(key);
  if (e == nullptr) return LineStyle{kInk, 1};
  LineStyle st{ToColor(e->colour), e->width_px};
  if (e->style == LegendStyle::kDashedLine) {
    st.dash = e->dash_on_px;
    st.gap = e->dash_off_px;
  }
  st.casing = kCasing;
  return st;
}

// The serial singularity's name for each mechanism (mechanisms::Index order).
const char* const kSerialSingularityLabel[2] = {"singularity, det J = 0", "serial (type-1) singularity, det B = 0"};

CurveLook LookOf(mech::CurveKind kind, mech::MechanismKind mechanism) {
  switch (kind) {
    case mech::CurveKind::kSerialSingularity:
      return {MapCurveStyle(kind), kSerialSingularityLabel[mech::Index(mechanism)]};
    case mech::CurveKind::kParallelSingularity:
      return {MapCurveStyle(kind), "parallel (type-2) singularity, det A = 0"};
    case mech::CurveKind::kJointLimit:
      return {MapCurveStyle(kind), "joint limit"};
    case mech::CurveKind::kReachBoundary:
      return {MapCurveStyle(kind), "workspace boundary (all modes)"};
  }
  return {};
}

// Curve vertices closer than this to the simplified polyline are dropped [figure units]: the marching
// squares put one vertex per cell, a pixel apart at 1024 cells, and stroking them all was most of Cairo's
// time in a map figure; a tenth of a pixel is below what anti-aliasing shows.
constexpr double kCurveTolerance = 0.1;

// 0x00RRGGBB, as Cairo's RGB24 pixels hold a colour.
std::uint32_t Xrgb(const Color& c) {
  return (std::uint32_t{ColorByte(c.r)} << 16) | (std::uint32_t{ColorByte(c.g)} << 8) | std::uint32_t{ColorByte(c.b)};
}

// Whether a line in style `top` stroked on the same path hides one in style `under`: an opaque casing (drawn
// solid, 2 units wider than the line) at least as wide as everything `under` draws.
bool Covers(const LineStyle& top, const LineStyle& under) {
  const double under_width = under.casing.a > 0 ? under.width + 2 : under.width;
  return top.casing.a >= 1 && top.width + 2 >= under_width;
}

}  // namespace

LineStyle MapCurveStyle(mech::CurveKind kind) {
  switch (kind) {
    case mech::CurveKind::kSerialSingularity:
      return LegendLine("serial_singularity");
    case mech::CurveKind::kParallelSingularity:
      return LegendLine("parallel_singularity");
    case mech::CurveKind::kJointLimit:
      return LegendLine("joint_limit");
    case mech::CurveKind::kReachBoundary:
      return LineStyle{kReachBoundaryColor, 1.2, 0, 0, Color{0.35, 0.35, 0.35}};
  }
  return {};
}

namespace {

// How close [cells] each vertex of a curve must lie to a vertex of the curves over it to count as hidden:
// the marching squares put a vertex on each cell edge a curve crosses, so the curves' vertices lie under a
// cell apart, and the casing over a reach boundary is wider than it by a pixel or more.
constexpr double kHiddenCells = 0.75;

// Whether every vertex of cv lies within kHiddenCells cells of a vertex of a curve for which covers(curve).
template <typename CoversFn>
bool HiddenUnderCovers(const mech::WorkspaceMap& map, const mech::Curve& cv, CoversFn covers) {
  const double tol = kHiddenCells * std::max(map.dx, map.dy);
  if (!(tol > 0) || cv.end <= cv.begin) return false;
  // The covering curves' vertices in buckets of tol x tol: a vertex within tol lies in the 3 x 3 around.
  const Eigen::Vector2d lo = map.box.min_W;
  const auto nx = static_cast<long>(std::ceil((map.box.max_W.x() - lo.x()) / tol)) + 1;
  const auto ny = static_cast<long>(std::ceil((map.box.max_W.y() - lo.y()) / tol)) + 1;
  auto bucket = [&](const Eigen::Vector2d& p, long* bx, long* by) {
    *bx = std::clamp(static_cast<long>(std::floor((p.x() - lo.x()) / tol)), 0L, nx - 1);
    *by = std::clamp(static_cast<long>(std::floor((p.y() - lo.y()) / tol)), 0L, ny - 1);
  };
  std::vector<std::pair<long, int>> grid;  // (bucket, vertex), sorted by bucket
  for (const mech::Curve& o : map.curves) {
    if (&o == &cv || !covers(o)) continue;
    for (int v = o.begin; v < o.end; ++v) {
      long bx = 0, by = 0;
      bucket(map.curve_points[static_cast<std::size_t>(v)], &bx, &by);
      grid.push_back({by * nx + bx, v});
    }
  }
  if (grid.empty()) return false;
  std::sort(grid.begin(), grid.end());
  for (int v = cv.begin; v < cv.end; ++v) {
    const Eigen::Vector2d& p = map.curve_points[static_cast<std::size_t>(v)];
    long bx = 0, by = 0;
    bucket(p, &bx, &by);
    bool near = false;
    for (long y = std::max(0L, by - 1); y <= std::min(ny - 1, by + 1) && !near; ++y) {
      for (long x = std::max(0L, bx - 1); x <= std::min(nx - 1, bx + 1) && !near; ++x) {
        auto it = std::lower_bound(grid.begin(), grid.end(), std::pair<long, int>{y * nx + x, -1});
        for (; it != grid.end() && it->first == y * nx + x; ++it) {
          if ((map.curve_points[static_cast<std::size_t>(it->second)] - p).norm() <= tol) {
            near = true;
            break;
          }
        }
      }
    }
    if (!near) return false;
  }
  return true;
}

}  // namespace

bool MapCurveDrawn(const mech::WorkspaceMap& map, std::size_t index, int mode, bool union_boundary) {
  // Whether a curve is drawn in the pass (0: the reach boundary, 1: the others) of this panel's mode.
  auto drawn = [&](const mech::Curve& cv, int pass) {
    const bool reach = cv.kind == mech::CurveKind::kReachBoundary;
    if (reach != (pass == 0)) return false;
    if (reach && mode >= 0 && !union_boundary) return false;
    return !(mode >= 0 && cv.mode >= 0 && cv.mode != mode);
  };
  auto same_points = [&](const mech::Curve& a, const mech::Curve& b) {
    return a.closed == b.closed && a.end - a.begin == b.end - b.begin &&
           std::equal(map.curve_points.begin() + a.begin, map.curve_points.begin() + a.end,
                      map.curve_points.begin() + b.begin);
  };
  const mech::Curve& cv = map.curves[index];
  const int pass = cv.kind == mech::CurveKind::kReachBoundary ? 0 : 1;
  if (!drawn(cv, pass)) return false;
  // A curve the same as one drawn before (the serial arm's det J = 0 circles belong to both postures) is
  // not stroked again: drawn twice it looks the same but for darker anti-aliased edges, at twice the cost.
  if (std::any_of(map.curves.data(), &cv,
                  [&](const mech::Curve& o) { return drawn(o, pass) && o.kind == cv.kind && same_points(o, cv); })) {
    return false;
  }
  // Nor is a reach boundary that the second pass strokes over with a casing at least as wide (the serial
  // arm's without joint limits: the det J = 0 circles; the five-bar's: its legs stretched or folded): every
  // vertex within kHiddenCells cells of a vertex of such curves, it would lie wholly underneath, all but a
  // grey tinge in the anti-aliased pixels of the casing's edges.
  if (pass == 0)
    return !HiddenUnderCovers(map, cv, [&](const mech::Curve& o) {
      return drawn(o, 1) && Covers(MapCurveStyle(o.kind), MapCurveStyle(cv.kind));
    });
  return true;
}

void DrawMapCurves(Figure& fig, const mech::WorkspaceMap& map, const PlotAxes& ax, int mode, bool union_boundary) {
  cairo_t* cr = fig.cairo();
  cairo_save(cr);
  cairo_rectangle(cr, ax.area.x, ax.area.y, ax.area.w, ax.area.h);
  cairo_clip(cr);
  std::vector<Point> pts;
  // The reach boundary first, the other curves over it.
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t k = 0; k < map.curves.size(); ++k) {
      const mech::Curve& cv = map.curves[k];
      if ((cv.kind == mech::CurveKind::kReachBoundary) != (pass == 0) || !MapCurveDrawn(map, k, mode, union_boundary)) {
        continue;
      }
      pts.clear();
      for (int v = cv.begin; v < cv.end; ++v) {
        const Eigen::Vector2d& q = map.curve_points[static_cast<std::size_t>(v)];
        pts.push_back({ax.X(q.x()), ax.Y(q.y())});
      }
      fig.Polyline(SimplifyPolyline(pts, kCurveTolerance), MapCurveStyle(cv.kind), cv.closed);
    }
  }
  cairo_restore(cr);
}

std::vector<int> MapPanels(const mech::WorkspaceMap& map, const MapImageOptions& opt) {
  if (opt.mode >= 0) return {opt.mode};
  if (opt.layer == MapLayer::kIndex) return {-1};
  std::vector<int> panels;
  for (int m = 0; m < static_cast<int>(map.modes.size()); ++m) panels.push_back(m);
  return panels;
}

namespace {

// The index colours in steps of 1/1024 (finer than 8-bit channels resolve), looked up per cell; slot
// kIndexSteps + 1 is the unreachable colour.
constexpr int kIndexSteps = 1024;

// Whether the cell colours may use AVX2 where the CPU has it (SetCellsAvx2ForTesting).
std::atomic<bool> g_avx2_allowed{true};

// The index layer: per mode in the panel its reachable cells and its definer field, looked up once.
struct PanelField {
  const std::uint8_t* reachable;
  const float* value;
  bool complement;  // the field holds 1 - definer (the joint-limit index)
};

#if defined(__SSE2__)
// PanelPainter's slots of row `row`'s first cells with AVX2, eight at a time, the best of the fields taken
// and rounded as its SSE2 and scalar loops do (max_ps(v, b) is b < v ? v : b, a NaN value keeping b); returns
// how many cells it did (a multiple of 8).
__attribute__((target("avx2"))) std::size_t IndexSlotsAvx2(const PanelField* fields, std::size_t count, std::size_t row,
                                                           std::size_t n, std::int32_t* slot) {
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f), half = _mm256_set1_ps(0.5f),
               none_yet = _mm256_set1_ps(-1.0f), steps = _mm256_set1_ps(static_cast<float>(kIndexSteps)),
               largest = _mm256_set1_ps(std::numeric_limits<float>::max());
  const __m256i no_slot = _mm256_set1_epi32(kIndexSteps + 1), zero_i = _mm256_setzero_si256();
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    __m256 b = none_yet;
    for (std::size_t f = 0; f < count; ++f) {
      const __m256i r =
          _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(fields[f].reachable + row + i)));
      const __m256 v = _mm256_loadu_ps(fields[f].value + row + i);
      b = _mm256_blendv_ps(b, _mm256_max_ps(v, b), _mm256_castsi256_ps(_mm256_cmpgt_epi32(r, zero_i)));
    }
    const __m256i reached = _mm256_castps_si256(_mm256_cmp_ps(b, zero, _CMP_GE_OQ));
    const __m256 t = _mm256_mul_ps(_mm256_and_ps(_mm256_min_ps(b, one), _mm256_cmp_ps(b, largest, _CMP_LE_OQ)), steps);
    const __m256i k = _mm256_cvttps_epi32(t);
    const __m256i up = _mm256_castps_si256(_mm256_cmp_ps(_mm256_sub_ps(t, _mm256_cvtepi32_ps(k)), half, _CMP_GE_OQ));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(slot + i),
                        _mm256_blendv_epi8(no_slot, _mm256_sub_epi32(k, up), reached));
  }
  // Clean upper halves for the SSE code that follows (GCC inserts no vzeroupper for a target attribute).
  _mm256_zeroupper();
  return i;
}
#endif

// The cells of one panel row by row, as Cairo's RGB24 pixels: the lookups (the index colours, the panel's
// fields) made once, then Row for each image row, so that a PNG figure takes the rows straight into its
// pixels (Figure::ImageXrgbRows) without a buffer of its own.
class PanelPainter {
 public:
  PanelPainter(const mech::WorkspaceMap& map, const MapImageOptions& opt, int panel_mode)
      : map_(map), opt_(opt), panel_mode_(panel_mode) {
    for (int s = 0; s <= kSteps; ++s) {
      lut_[static_cast<std::size_t>(s)] = Xrgb(DefinerColor(static_cast<double>(s) / kSteps));
    }
    lut_[kSteps + 1] = unreachable_;
    if (opt.layer == MapLayer::kIndex) {
      for (int m = 0; m < static_cast<int>(map.modes.size()); ++m) {
        if (panel_mode >= 0 && m != panel_mode) continue;
        const mech::ModeFields& f = map.modes[static_cast<std::size_t>(m)];
        const mech::CellVector<float>* v = &f.index;
        if (opt.index == MapIndex::kA && !f.index_a.empty()) v = &f.index_a;
        if (opt.index == MapIndex::kB && !map.index_b.empty()) v = &map.index_b;
        if (opt.index == MapIndex::kLimit) v = &f.limit_index;
        fields_.push_back({f.reachable.data(), v->data(), opt.index == MapIndex::kLimit});
      }
    }
    float_rows_ = std::none_of(fields_.begin(), fields_.end(), [](const Field& f) { return f.complement; });
    if (float_rows_) {
      best_f_.resize(static_cast<std::size_t>(map.nx));
      slot_.resize(best_f_.size());
    } else {
      best_.resize(static_cast<std::size_t>(map.nx));
    }
  }

  // Image row r (0 at the top: the map's row ny - 1 - r) into out, nx pixels.
  void Row(int r, std::uint32_t* out) {
    const int j = map_.ny - 1 - r;
    if (opt_.layer == MapLayer::kIndex && float_rows_) {
      IndexRowInFloats(j, out);
    } else if (opt_.layer == MapLayer::kIndex) {
      IndexRowInDoubles(j, out);
    } else {
      TintRow(j, out);
    }
  }

 private:
  static constexpr int kSteps = kIndexSteps;
  using Field = PanelField;

  // Without a complemented field the row's best is taken in floats (the same maximum as in doubles) and
  // rounded exactly: t = b * kSteps is exact in floats, so (t + 0.5) truncated is trunc(t) + (frac(t) >= 0.5).
  // The LUT slots and the lookups are separate loops.
  void IndexRowInFloats(int j, std::uint32_t* out) {
    // Locals, not members, in the loops: the compiler then keeps them in registers.
    const std::size_t n = best_f_.size(), row = static_cast<std::size_t>(j) * n;
    float* const best = best_f_.data();
    std::int32_t* const slot = slot_.data();
    std::size_t done = 0;  // cells whose slots AVX2 gave
#if defined(__SSE2__)
    if (avx2_) done = IndexSlotsAvx2(fields_.data(), fields_.size(), row, n, slot);
#endif
    std::fill(best + done, best + n, -1.0f);
    for (const Field& f : fields_) {
      const std::uint8_t* reach = f.reachable + row;
      const float* value = f.value + row;
      for (std::size_t i = done; i < n; ++i) {
        const float v = value[i], b = best[i];  // both read unconditionally: the loop has no branch
        const float m = b < v ? v : b;          // std::max: a NaN value keeps b
        best[i] = reach[i] != 0 ? m : b;
      }
    }
    std::size_t i = done;
#if defined(__SSE2__)
    // Four cells at a time (GCC does not vectorize the float compares of the loop below under
    // -ftrapping-math): min_ps(b, 1) is std::min(b, 1) for every b but NaN, which best never holds.
    const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f), half = _mm_set1_ps(0.5f),
                 steps = _mm_set1_ps(static_cast<float>(kSteps)),
                 largest = _mm_set1_ps(std::numeric_limits<float>::max());
    const __m128i none = _mm_set1_epi32(kSteps + 1);
    for (; i + 4 <= n; i += 4) {
      const __m128 b = _mm_loadu_ps(best + i);
      const __m128i reached = _mm_castps_si128(_mm_cmpge_ps(b, zero));
      const __m128 t = _mm_mul_ps(_mm_and_ps(_mm_min_ps(b, one), _mm_cmple_ps(b, largest)), steps);  // +inf: 0
      const __m128i k = _mm_cvttps_epi32(t);
      const __m128i up = _mm_castps_si128(_mm_cmpge_ps(_mm_sub_ps(t, _mm_cvtepi32_ps(k)), half));  // -1: up
      const __m128i s = _mm_sub_epi32(k, up);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(slot + i),
                       _mm_or_si128(_mm_and_si128(reached, s), _mm_andnot_si128(reached, none)));
    }
#endif
    for (; i < n; ++i) {
      const float b = best[i];
      const float t = (b <= std::numeric_limits<float>::max() ? std::min(b, 1.0f) : 0.0f) * kSteps;  // +inf: 0
      const auto k = static_cast<std::int32_t>(t);
      slot[i] = b >= 0.0f ? k + (t - static_cast<float>(k) >= 0.5f ? 1 : 0) : kSteps + 1;
    }
    // Four lookups per step, the slots read first: out may alias slot for all the compiler knows.
    const std::uint32_t* const lut = lut_.data();
    std::size_t q = 0;
    for (; q + 4 <= n; q += 4) {
      const std::int32_t s0 = slot[q], s1 = slot[q + 1], s2 = slot[q + 2], s3 = slot[q + 3];
      out[q] = lut[s0];
      out[q + 1] = lut[s1];
      out[q + 2] = lut[s2];
      out[q + 3] = lut[s3];
    }
    for (; q < n; ++q) out[q] = lut[slot[q]];
  }

  // The best definer of the row's cells over the panel's modes, -1 where none reaches (one pass per mode,
  // which the compiler vectorizes), then the colours; doubles, the same colours as cell by cell.
  void IndexRowInDoubles(int j, std::uint32_t* out) {
    const std::size_t n = best_.size(), row = static_cast<std::size_t>(j) * n;
    double* const best = best_.data();
    std::fill(best, best + n, -1.0);
    for (const Field& f : fields_) {
      const std::uint8_t* reach = f.reachable + row;
      const float* value = f.value + row;
      for (std::size_t i = 0; i < n; ++i) {
        const double d = f.complement ? 1.0 - value[i] : static_cast<double>(value[i]);
        best[i] = reach[i] != 0 ? std::max(best[i], d) : best[i];
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      const double b = best[i];
      out[i] = b >= 0.0 ? lut_[static_cast<std::size_t>((std::isfinite(b) ? std::min(b, 1.0) : 0.0) * kSteps + 0.5)]
                        : unreachable_;
    }
  }

  // The modes and aspects layers: the panel's mode tinted by its index, or each aspect by its own tint.
  void TintRow(int j, std::uint32_t* out) const {
    for (int i = 0; i < map_.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * map_.nx + i;
      // One aspect shown: the rest of the workspace (every mode's reach) in a light ground around it.
      Color col = opt_.aspect >= 0 && map_.reachable_any[k] ? kOutsideAspectColor : kUnreachableColor;
      if (panel_mode_ >= 0 && map_.modes[static_cast<std::size_t>(panel_mode_)].reachable[k]) {
        const mech::ModeFields& f = map_.modes[static_cast<std::size_t>(panel_mode_)];
        if (opt_.layer == MapLayer::kModes) {
          col = Tint(AspectTint(static_cast<std::size_t>(panel_mode_)), f.index[k]);
        } else {
          const int a = f.aspect[k];
          if (opt_.aspect >= 0 && a != opt_.aspect) {
            col = kOutsideAspectColor;
          } else if (a < 0) {
            col = kNoAspectColor;
          } else {
            col = Tint(AspectTint(static_cast<std::size_t>(a)), f.index[k]);
          }
        }
      }
      out[i] = Xrgb(col);
    }
  }

  const mech::WorkspaceMap& map_;
  const MapImageOptions& opt_;
  const int panel_mode_;
  const std::uint32_t unreachable_ = Xrgb(kUnreachableColor);
  std::array<std::uint32_t, kSteps + 2> lut_{};
  std::vector<Field> fields_;
  bool float_rows_ = true;
#if defined(__SSE2__)
  const bool avx2_ = g_avx2_allowed.load(std::memory_order_relaxed) && __builtin_cpu_supports("avx2");
#endif
  std::vector<float> best_f_;
  std::vector<std::int32_t> slot_;
  std::vector<double> best_;
};

}  // namespace

void SetCellsAvx2ForTesting(bool allowed) { g_avx2_allowed.store(allowed, std::memory_order_relaxed); }

std::vector<std::uint32_t> MapPanelPixels(const mech::WorkspaceMap& map, const MapImageOptions& opt, int panel_mode) {
  std::vector<std::uint32_t> px(static_cast<std::size_t>(map.Cells()));
  PanelPainter painter(map, opt, panel_mode);
  // Bottom row first: the fields' rows are read in memory order (backwards they cost a tenth more).
  for (int r = map.ny; r-- > 0;) painter.Row(r, px.data() + static_cast<std::size_t>(r) * map.nx);
  return px;
}

std::vector<std::uint8_t> MapPanelCells(const mech::WorkspaceMap& map, const MapImageOptions& opt, int panel_mode) {
  const std::vector<std::uint32_t> px = MapPanelPixels(map, opt, panel_mode);
  std::vector<std::uint8_t> rgb(px.size() * 3);
  for (std::size_t k = 0; k < px.size(); ++k) {
    rgb[3 * k] = static_cast<std::uint8_t>(px[k] >> 16);
    rgb[3 * k + 1] = static_cast<std::uint8_t>(px[k] >> 8);
    rgb[3 * k + 2] = static_cast<std::uint8_t>(px[k]);
  }
  return rgb;
}

// Per mechanism (mechanisms::Index order): the modes layer's title and the index that shades the aspects.
const char* const kModesLayerTitle[2] = {
    "Postures layer: where each posture (inverse solution) reaches, shaded by index_j",
    "Working-modes layer: where each of the four inverse solutions reaches, shaded by index_a \u00d7 index_b"};
const char* const kAspectIndexName[2] = {"index_j", "index_a × index_b"};

std::string MapLayerTitle(const mech::WorkspaceMap& map, const MapImageOptions& opt) {
  switch (opt.layer) {
    case MapLayer::kIndex:
      return std::string("Index layer: ") + IndexName(opt.index) + ", green 1 safe to red 0 " +
             (opt.index == MapIndex::kLimit ? "at a joint stop; " : "singular; ") + ModeName(map.mechanism, opt.mode);
    case MapLayer::kModes:
      return kModesLayerTitle[mech::Index(map.mechanism)];
    case MapLayer::kAspects: {
      const bool limits = std::any_of(map.curves.begin(), map.curves.end(),
                                      [](const mech::Curve& c) { return c.kind == mech::CurveKind::kJointLimit; });
      std::string s = "Aspects layer: " + std::to_string(map.aspects.size()) + " singularity-free regions" +
                      (limits ? " within the joint limits" : "") + ", one tint each, darker toward a singularity (" +
                      kAspectIndexName[mech::Index(map.mechanism)] + ")";
      if (opt.aspect >= 0) {
        s = "Aspects layer: aspect " + std::to_string(opt.aspect) + " of " + std::to_string(map.aspects.size()) +
            " (a maximal singularity-free region" + (limits ? " within the joint limits" : "") +
            ") inside the whole workspace of both postures, darker toward a singularity";
      }
      return s;
    }
  }
  return "";
}

std::string LinkageTitle(const mech::Linkage& l) {
  const std::span<const double> v = mech::GeometryLengths(l);
  std::string out = std::string(mech::DisplayName(mech::Kind(l))) + ", ";
  if (mech::IsSerial(l)) return out + "L1 = " + CaptionNumber(v[0]) + " m, L2 = " + CaptionNumber(v[1]) + " m";
  out += "L0..L4 = ";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i > 0 ? ", " : "") + CaptionNumber(v[i]);
  return out + " m";
}

std::string MapTitle(const mech::Linkage& l) {
  std::string title = LinkageTitle(l);
  const std::array<mech::JointLimit, 2>& limits = mech::Limits(l);
  for (int j = 0; j < 2; ++j) {
    if (limits[j].enabled) {
      // No-break spaces: a wrapped title keeps the interval on one line.
      title += ", \u03b8" + std::to_string(j + 1) + "\u00a0\u2208\u00a0[" + CaptionNumber(limits[j].min) + ",\u00a0" +
               CaptionNumber(limits[j].max) + "]\u00a0rad";
    }
  }
  if (!limits[0].enabled && !limits[1].enabled) title += ", no\u00a0joint\u00a0limits";
  return title;
}

std::optional<std::string> WriteMapFigure(const mech::WorkspaceMap& map, const MapImageOptions& opt,
                                          const std::string& path, MapFigureSize* size) {
  const std::vector<int> panels = MapPanels(map, opt);
  // One figure unit per cell, panels at least 240 units wide so that the text fits.
  const double scale = std::max(1.0, 240.0 / map.nx);
  const double pw = map.nx * scale, ph = map.ny * scale;
  const int cols = panels.size() > 1 ? 2 : 1;
  const int rows = (static_cast<int>(panels.size()) + cols - 1) / cols;
  constexpr double kLeft = 62, kRight = 18, kGapX = 62, kCaptionH = 20, kTickH = 40, kMargin = 12;
  const double width = kLeft + cols * pw + (cols - 1) * kGapX + kRight;

  // Legend: the curve kinds some panel draws, the grounds some panel shows, the colour bar of the index layer.
  bool has_kind[4] = {false, false, false, false};
  for (std::size_t k = 0; k < map.curves.size(); ++k) {
    for (const int mode : panels) {
      if (MapCurveDrawn(map, k, mode, opt.aspect >= 0)) has_kind[static_cast<int>(map.curves[k].kind)] = true;
    }
  }
  std::vector<LegendItem> legend;
  for (const auto kind : {mech::CurveKind::kParallelSingularity, mech::CurveKind::kSerialSingularity,
                          mech::CurveKind::kJointLimit, mech::CurveKind::kReachBoundary}) {
    if (!has_kind[static_cast<int>(kind)]) continue;
    const CurveLook look = LookOf(kind, map.mechanism);
    legend.push_back({look.label, LegendItem::Kind::kLine, look.line});
  }
  // The grounds the panels' cells show, to name only those: row by row, until all three are seen.
  const std::array<std::uint32_t, 3> grounds{Xrgb(kUnreachableColor), Xrgb(kNoAspectColor), Xrgb(kOutsideAspectColor)};
  std::vector<std::uint32_t> shown;
  std::vector<std::uint32_t> cells_row(static_cast<std::size_t>(map.nx));
  for (const int mode : panels) {
    PanelPainter painter(map, opt, mode);
    for (int r = map.ny; r-- > 0 && shown.size() < grounds.size();) {
      painter.Row(r, cells_row.data());
      for (const std::uint32_t c : grounds) {
        if (std::find(shown.begin(), shown.end(), c) == shown.end() &&
            std::find(cells_row.begin(), cells_row.end(), c) != cells_row.end()) {
          shown.push_back(c);
        }
      }
    }
  }
  const auto drawn = [&](const Color& c) { return std::find(shown.begin(), shown.end(), Xrgb(c)) != shown.end(); };
  if (drawn(kUnreachableColor)) {
    legend.push_back({opt.aspect >= 0 ? "outside the workspace" : "no solution in the panel's mode(s)",
                      LegendItem::Kind::kSwatch,
                      {},
                      kUnreachableColor});
  }
  if (opt.layer == MapLayer::kAspects && drawn(kNoAspectColor)) {
    legend.push_back({"reachable, in no aspect (a sliver on a curve)", LegendItem::Kind::kSwatch, {}, kNoAspectColor});
  }
  if (opt.layer == MapLayer::kAspects && drawn(kOutsideAspectColor)) {
    legend.push_back(
        {"the rest of the workspace (other aspects, any mode)", LegendItem::Kind::kSwatch, {}, kOutsideAspectColor});
  }

  // Measure the text first (a throw-away figure of the same format), then lay out.
  TextStyle title_style;
  title_style.size = 15;
  title_style.bold = true;
  title_style.max_width = width - 2 * kMargin;
  TextStyle sub_style;
  sub_style.size = 12;
  sub_style.max_width = width - 2 * kMargin;
  const std::string subtitle = MapLayerTitle(map, opt);
  double title_h = 0, sub_h = 0, legend_h = 0;
  int legend_cols = 2;
  {
    std::unique_ptr<Figure> probe;
    if (auto e = Figure::Create(path, width, 1, &probe)) return e;  // text sizes do not depend on the height
    title_h = probe->MeasureText(opt.title, title_style).y;
    sub_h = probe->MeasureText(subtitle, sub_style).y;
    Point ls = probe->MeasureLegend(legend, legend_cols);
    while (ls.x > width - 2 * kMargin && legend_cols > 1) ls = probe->MeasureLegend(legend, --legend_cols);
    legend_h = ls.y;
  }
  const bool color_bar = opt.layer == MapLayer::kIndex;
  const double top = kMargin + title_h + 4 + sub_h + 10;
  const double panels_h = rows * (kCaptionH + ph + kTickH);
  const double legend_top = top + panels_h + 4;
  const double bar_block = color_bar ? 48 : 0;
  const double height = legend_top + legend_h + bar_block + kMargin;

  std::unique_ptr<Figure> fig;
  if (auto e = Figure::Create(path, width, height, &fig)) return e;
  auto panel_area = [&](std::size_t p) {
    const int c = static_cast<int>(p) % cols, r = static_cast<int>(p) / cols;
    return Rect{kLeft + c * (pw + kGapX), top + r * (kCaptionH + ph + kTickH) + kCaptionH, pw, ph};
  };
  // The cells first: a PNG lays its paper only around the first panel's (Figure::ImageXrgbRows), and nothing
  // drawn later reaches into a panel but its own curves and frame.
  for (std::size_t p = 0; p < panels.size(); ++p) {
    PanelPainter painter(map, opt, panels[p]);
    fig->ImageXrgbRows(panel_area(p), map.nx, map.ny, [&](int row, std::uint32_t* out) { painter.Row(row, out); });
  }
  fig->Text(kMargin, kMargin, opt.title, title_style);
  TextStyle sub = sub_style;
  fig->Text(kMargin, kMargin + title_h + 4, subtitle, sub);

  for (std::size_t p = 0; p < panels.size(); ++p) {
    const Rect area = panel_area(p);
    const int mode = panels[p];
    std::string caption = ModeName(map.mechanism, mode);
    if (opt.layer == MapLayer::kAspects && mode >= 0) {
      const int count = map.AspectCount(mode);
      caption += ": " + std::to_string(count) + (count == 1 ? " aspect" : " aspects");
    }
    TextStyle cap;
    cap.size = 12;
    cap.bold = true;
    cap.v = Align::kEnd;
    fig->Text(area.x, area.y - 4, caption, cap);

    // Curves of this panel's mode and of every mode; the union's boundary on the union's panel only.
    const PlotAxes ax{area, map.box.min_W.x(), map.box.max_W.x(), map.box.min_W.y(), map.box.max_W.y()};
    DrawMapCurves(*fig, map, ax, mode, opt.aspect >= 0);
    fig->DrawAxes(ax, "x [m]", "y [m]", std::nullopt, std::nullopt, false);
  }

  fig->Legend(kMargin, legend_top, legend, legend_cols);
  if (color_bar) {
    const double bar_w = std::min(260.0, width - 2 * kMargin);
    fig->ColorBar({kMargin, legend_top + legend_h + 20, bar_w, 10}, IndexName(opt.index),
                  opt.index == MapIndex::kLimit ? "at a stop" : "singular", "safe");
  }
  if (size != nullptr) *size = {width, height};
  return fig->Finish();
}

}  // namespace kinhaptics::figures
