// The legend boxes in the 3-D view: one per mechanism, listing only the layers shown, in the colours and
// line styles of figures/legend.h (which the `map` pictures read too).
#include <imgui.h>

#include <algorithm>
#include <array>
#include <cstdio>

#include "app.h"
#include "app_state.h"

namespace kinhaptics::gui {
namespace {

ImU32 Col(const figures::LegendRgb& c, int alpha = 255) { return IM_COL32(c.r, c.g, c.b, alpha); }

// Whether a legend entry applies to a mechanism of this kind.
bool AppliesTo(const figures::LegendEntry& e, mechanisms::MechanismKind k) {
  return k == mechanisms::MechanismKind::kSerial ? e.serial : e.fivebar;
}

// Background of the legend boxes (the screenshot checker counts it).
constexpr figures::LegendRgb kBoxColour{24, 26, 31};

// What the view draws besides the map layers (not in the `map` pictures, so not in figures/legend.h): the
// case's obstacles and their lit rim, the coupler spring, the compare ghost, the serial arm's other posture
// and the other working modes' singular curves. Their colours are the ones app.cpp and compare_view.cpp draw.
constexpr std::array<figures::LegendEntry, 6> kViewEntries{{
    {"view",
     "obstacle",
     "obstacle (E and links keep out)",
     {140, 102, 69},
     figures::LegendStyle::kFill,
     0,
     0,
     0,
     true,
     true},
    {"view",
     "obstacle_rim",
     "lit rim: held on the obstacle",
     {255, 153, 0},
     figures::LegendStyle::kSolidLine,
     3,
     0,
     0,
     true,
     true},
    {"view",
     "spring",
     "coupler spring: proxy to E",
     {242, 242, 242},
     figures::LegendStyle::kSolidLine,
     2,
     0,
     0,
     true,
     true},
    {"view",
     "compare_ghost",
     "compare ghost (other behaviour)",
     {115, 230, 255},
     figures::LegendStyle::kGhostLine,
     3,
     0,
     0,
     true,
     true},
    {"view",
     "posture_ghost",
     "other posture at the same E",
     {255, 191, 89},
     figures::LegendStyle::kGhostLine,
     3,
     0,
     0,
     true,
     false},
    {"view",
     "all_modes",
     "singular curves, other modes",
     {170, 170, 182},
     figures::LegendStyle::kDashedLine,
     1,
     6,
     6,
     true,
     true},
}};

}  // namespace

std::vector<const figures::LegendEntry*> App::LegendShown(int m) const {
  const Side& s = session_.side(m);
  const auto& limits = mech::Limits(s.params.linkage);
  const bool any_limit = limits[0].enabled || limits[1].enabled;
  std::vector<const figures::LegendEntry*> out;
  for (const figures::LegendEntry& e : figures::kLegendEntries) {
    if (!AppliesTo(e, s.kind())) continue;
    const bool on =
        (e.layer == "index" && view_.layers.index) || (e.layer == "reachable" && view_.layers.reachable) ||
        (e.layer == "singular" && view_.layers.singular) || (e.layer == "aspects" && view_.layers.aspects) ||
        (e.layer == "limits" && view_.layers.limits && any_limit) || (e.layer == "ghosts" && view_.layers.ghosts);
    if (on) out.push_back(&e);
  }
  bool obstacles = false;
  if (session_.current_case() >= 0) {
    const scenes::StudyCase& c = session_.scene().cases[static_cast<std::size_t>(session_.current_case())];
    obstacles = mech::Index(c.mechanism) == m && !c.obstacles.empty();
  }
  for (const figures::LegendEntry& e : kViewEntries) {
    if (!AppliesTo(e, s.kind())) continue;
    const bool on = ((e.key == "obstacle" || e.key == "obstacle_rim") && obstacles) || e.key == "spring" ||
                    (e.key == "compare_ghost" && s.snap.compare) || (e.key == "posture_ghost" && view_.other_posture) ||
                    (e.key == "all_modes" && view_.layers.all_modes && view_.layers.singular);
    if (on) out.push_back(&e);
  }
  return out;
}

void App::DrawLegends() {
  legend_rect_ = {};
  if (!view_.legend) return;
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const Viewport& vp = frame_.view;
  const float line_h = ImGui::GetTextLineHeight() + 4;
  constexpr float kPad = 8, kSwatch = 30, kGap = 6, kColumnGap = 14;
  const ImU32 text_col = IM_COL32(235, 235, 240, 255);
  struct Box {
    char title[96] = "", ramp_label[128] = "", friction_label[96] = "";
    bool ramp = false;
    std::vector<const figures::LegendEntry*> items;
    float col_w = 0, w = 0, h = 0;
  };
  std::array<Box, 2> boxes;
  for (const auto& sp : session_.sides()) {
    const int m = sp->index;
    Box& bx = boxes[static_cast<std::size_t>(m)];
    const std::vector<const figures::LegendEntry*> shown = LegendShown(m);
    // A title; the ramp (its formula, its bar from 0 to 1) when the index layer is shown; then the other
    // entries two to a row.
    // The ramp is there whatever the layers: the cursor and the trajectory (and the links, when coloured by
    // it) always wear the definer's colours.
    std::snprintf(bx.title, sizeof bx.title, "%s: %s definer d, 0 danger .. 1 safe", TitleName(sp->kind()).c_str(),
                  mechanisms::ToString(sp->params.rendering).data());
    std::snprintf(bx.ramp_label, sizeof bx.ramp_label, "d = %s;  colours %s",
                  mechanisms::DefinerFormula(sp->kind(), sp->params.rendering).data(),
                  view_.layers.index
                      ? (view_.link_index_colours ? "map, links, cursor, trajectory" : "map, cursor, trajectory")
                      : (view_.link_index_colours ? "links, cursor, trajectory" : "cursor, trajectory"));
    bx.ramp = true;
    std::snprintf(bx.friction_label, sizeof bx.friction_label, "friction c below f2, none above f1");
    float label_w = 0;
    for (const figures::LegendEntry* e : shown) {
      if (e->style == figures::LegendStyle::kRamp) {
        continue;
      } else {
        bx.items.push_back(e);
        label_w = std::max(label_w, ImGui::CalcTextSize(e->label.data(), e->label.data() + e->label.size()).x);
      }
    }
    bx.col_w = kSwatch + kGap + label_w;
    const int rows = static_cast<int>(bx.items.size() + 1) / 2;
    bx.w = std::max(ImGui::CalcTextSize(bx.title).x, bx.items.size() > 1 ? 2 * bx.col_w + kColumnGap : bx.col_w);
    if (bx.ramp) bx.w = std::max(bx.w, ImGui::CalcTextSize(bx.ramp_label).x);
    bx.w += 2 * kPad;
    bx.h = static_cast<float>(1 + (bx.ramp ? 3 : 0) + rows) * line_h - 2 + 2 * kPad;
  }
  // The left mechanism's (the serial arm's): the view's bottom-left corner; the right one's: bottom-right, or
  // top-right when the two would meet.
  const bool side_by_side = boxes[0].w + boxes[1].w + 30 <= static_cast<float>(vp.width);
  for (const auto& sp : session_.sides()) {
    const int m = sp->index;
    const Box& bx = boxes[static_cast<std::size_t>(m)];
    if (bx.w <= 0) continue;
    const float w = bx.w, h = bx.h;
    // The box goes to the view's corner on its mechanism's side of x = 0 (Session::ApplyScene places them).
    const bool right = sp->offset.x() >= 0;
    const float x0 = right ? static_cast<float>(vp.x + vp.width) - 10 - w : static_cast<float>(vp.x) + 10;
    // At the top, below the error banners (they are placed first and go over everything).
    float top = static_cast<float>(vp.y) + 10;
    for (const Banner& b : banners_) {
      if (b.rect[0] < x0 + w && x0 < b.rect[2]) top = std::max(top, static_cast<float>(b.rect[3]) + 8);
    }
    const float y0 = right && !side_by_side ? top : static_cast<float>(vp.y + vp.height) - 10 - h;
    const char* title = bx.title;
    const char* ramp_label = bx.ramp_label;
    const bool ramp = bx.ramp;
    const std::vector<const figures::LegendEntry*>& items = bx.items;
    const float col_w = bx.col_w;
    dl->AddRectFilled(ImVec2(x0, y0), ImVec2(x0 + w, y0 + h), Col(kBoxColour, 235), 5.f);
    dl->AddRect(ImVec2(x0, y0), ImVec2(x0 + w, y0 + h), IM_COL32(90, 92, 100, 255), 5.f);
    legend_rect_[static_cast<std::size_t>(m)] = {x0, y0, x0 + w, y0 + h};
    layout_.Block("legend", std::string(mechanisms::ToString(sp->kind())), {x0, y0, x0 + w, y0 + h});
    const float tx = x0 + kPad;
    float y = y0 + kPad;
    dl->AddText(ImVec2(tx, y), text_col, title);
    y += line_h;
    if (ramp) {
      dl->AddText(ImVec2(tx, y), text_col, ramp_label);
      y += line_h;
      const float bx0 = tx + ImGui::CalcTextSize("0 ").x, bx1 = x0 + w - kPad - ImGui::CalcTextSize(" 1").x;
      constexpr int kSteps = 24;
      for (int i = 0; i < kSteps; ++i) {
        const float a = bx0 + (bx1 - bx0) * static_cast<float>(i) / kSteps;
        const float b = bx0 + (bx1 - bx0) * static_cast<float>(i + 1) / kSteps;
        const ImU32 ca = Col(figures::LegendRampColour(static_cast<double>(i) / kSteps));
        const ImU32 cb = Col(figures::LegendRampColour(static_cast<double>(i + 1) / kSteps));
        dl->AddRectFilledMultiColor(ImVec2(a, y + 2), ImVec2(b + 0.5f, y + line_h - 4), ca, cb, cb, ca);
      }
      dl->AddText(ImVec2(tx, y), text_col, "0");
      dl->AddText(ImVec2(bx1 + 4, y), text_col, "1");
      // The friction law's factors on the ramp: the friction is c at and below f2, none above f1.
      const mech::FrictionLaw& law = sp->params.friction;
      for (const auto& [f, name] : {std::pair{law.f2, "f2"}, std::pair{law.f1, "f1"}}) {
        const float fx = bx0 + (bx1 - bx0) * static_cast<float>(std::clamp(f, 0.0, 1.0));
        dl->AddLine(ImVec2(fx, y), ImVec2(fx, y + line_h - 2), Col(figures::kLegendOutline), 4.f);
        dl->AddLine(ImVec2(fx, y), ImVec2(fx, y + line_h - 2), IM_COL32(255, 255, 255, 255), 2.f);
        const float nw = ImGui::CalcTextSize(name).x;
        dl->AddText(ImVec2(fx - nw / 2, y + line_h - 2), text_col, name);
      }
      // Their values after the names: the friction is c at d <= f2, none above f1.
      const float lx = bx0 + (bx1 - bx0) * static_cast<float>(std::clamp(law.f1, 0.0, 1.0)) + 14;
      if (lx + ImGui::CalcTextSize(bx.friction_label).x <= x0 + w - kPad) {
        dl->AddText(ImVec2(lx, y + line_h - 2), IM_COL32(200, 200, 206, 255), bx.friction_label);
      }
      y += 2 * line_h - 2;
    }
    const ImU32 outline = Col(figures::kLegendOutline);
    for (std::size_t k = 0; k < items.size(); ++k) {
      const figures::LegendEntry& e = *items[k];
      const float ex = tx + static_cast<float>(k % 2) * (col_w + kColumnGap);
      const float ey = y + static_cast<float>(k / 2) * line_h;
      const float cy = ey + line_h / 2 - 2, sx1 = ex + kSwatch;
      const float lw = static_cast<float>(e.width_px);
      switch (e.style) {
        case figures::LegendStyle::kRamp:
          break;
        case figures::LegendStyle::kFill:
          dl->AddRectFilled(ImVec2(ex, ey + 3), ImVec2(sx1, ey + line_h - 5), Col(e.colour));
          break;
        case figures::LegendStyle::kTints: {
          const float step = kSwatch / 4;
          for (int i = 0; i < 4; ++i) {
            const float fi = static_cast<float>(i);
            dl->AddRectFilled(ImVec2(ex + fi * step, ey + 3), ImVec2(ex + (fi + 1) * step, ey + line_h - 5),
                              Col(figures::kAspectTints[static_cast<std::size_t>(i)]));
          }
          break;
        }
        case figures::LegendStyle::kSolidLine:
        case figures::LegendStyle::kGhostLine:
          dl->AddLine(ImVec2(ex, cy), ImVec2(sx1, cy), outline, lw + 2);
          dl->AddLine(ImVec2(ex, cy), ImVec2(sx1, cy), Col(e.colour), lw);
          break;
        case figures::LegendStyle::kDashedLine: {
          dl->AddLine(ImVec2(ex, cy), ImVec2(sx1, cy), outline, lw + 2);
          const float on = static_cast<float>(std::max(2.0, e.dash_on_px / 2));
          const float off = static_cast<float>(std::max(2.0, e.dash_off_px / 2));
          for (float x = ex; x < sx1; x += on + off) {
            dl->AddLine(ImVec2(x, cy), ImVec2(std::min(sx1, x + on), cy), Col(e.colour), lw);
          }
          break;
        }
      }
      dl->AddText(ImVec2(sx1 + kGap, ey), text_col, e.label.data(), e.label.data() + e.label.size());
    }
  }
}

}  // namespace kinhaptics::gui
