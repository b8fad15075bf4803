// Text in the view besides the labels and legends: the help overlay (F1 or ?), the joint and link names on
// demand (N), and the grid's scale.
#include <imgui.h>

#include <cmath>
#include <cstdio>

#include "app.h"
#include "app_state.h"
#include "draw.h"
#include "kinhaptics/mechanisms/linkage.h"

namespace kinhaptics::gui {
namespace {

using mechanisms::kDegPerRad;

void Outlined(ImDrawList* dl, const ImVec2& at, ImU32 col, const char* text) {
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx != 0 || dy != 0) {
        dl->AddText(ImVec2(at.x + static_cast<float>(dx), at.y + static_cast<float>(dy)), IM_COL32(8, 8, 10, 255),
                    text);
      }
    }
  }
  dl->AddText(at, col, text);
}

}  // namespace

void App::DrawHelp() {
  if (!view_.help) return;
  const Viewport& vp = frame_.view;
  ImGui::SetNextWindowPos(ImVec2(static_cast<float>(vp.x + vp.width / 2), static_cast<float>(vp.y + vp.height / 2)),
                          ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowBgAlpha(0.95f);
  if (ImGui::Begin("Help (F1, ? or Esc to close)", &view_.help,
                   ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoMove)) {
    ImGui::TextUnformatted("Mouse");
    ImGui::BulletText("left button on an end-effector (within 40 px): catch it and drag");
    ImGui::BulletText("right button: rotate the view; middle button or wheel: zoom");
    ImGui::TextUnformatted("Keys (over the view)");
    ImGui::BulletText("R or Home: reset the view (the start view)");
    ImGui::BulletText("T: show or hide the trajectories; C: clear them");
    ImGui::BulletText("L: the legends; N: the joint and link names");
    ImGui::BulletText("Ctrl+Z: undo the last parameter or mode change");
    ImGui::BulletText("F1 or ?: this help; Esc closes it");
    ImGui::TextUnformatted("Colours");
    ImGui::BulletText("cursor and trajectory: the active definer, green safe to red dangerous;");
    ImGui::TextUnformatted("    the cursor grows up to twice its size near danger");
    ImGui::BulletText("the legends in the view's corners explain every layer shown");
    ImGui::BulletText("origin yellow, target pink, obstacles brown (their rim lights up orange on contact)");
    ImGui::TextUnformatted("What you feel");
    ImGui::BulletText("with a stylus or a Haply: friction and stops as forces on your hand");
    ImGui::BulletText("with the mouse no force reaches your hand: the friction is pseudo-haptic. The drawn");
    ImGui::TextUnformatted("    cursor lags behind the pointer where the friction is high (near singularities and");
    ImGui::TextUnformatted("    joint limits), so the end-effector feels held back; the system pointer is hidden");
    ImGui::TextUnformatted("    over the view so that the lag shows");
  }
  ImGui::End();
}

void App::DrawNames() {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const Viewport& vp = frame_.view;
  dl->PushClipRect(ImVec2(static_cast<float>(vp.x), static_cast<float>(vp.y)),
                   ImVec2(static_cast<float>(vp.x + vp.width), static_cast<float>(vp.y + vp.height)));
  // The joint and link names first (they sit at their joints), then the grid's scale where it is free.
  DrawJointNames(dl);
  // The grid's scale: a dimension line over one square at the grid's front edge, on the first square (from
  // the one under the point looked at outwards) whose line and text keep off the legends and the labels.
  {
    constexpr double kSpacing = 0.05;  // DrawGrid's spacing in BuildGeometry [m]
    const double x_mid = std::floor(frame_.camera.target.x() / kSpacing) * kSpacing;
    const char* text = "grid 50 mm";
    const ImVec2 sz = ImGui::CalcTextSize(text);
    for (int k : {0, 1, -1, 2, -2, 3, -3, 4, -4}) {
      const double x0 = x_mid + k * kSpacing;
      const auto a = frame_.camera.Project(vp, {x0, grid_lo_.y(), 0});
      const auto b = frame_.camera.Project(vp, {x0 + kSpacing, grid_lo_.y(), 0});
      if (!a || !b) continue;
      const ImVec2 pa(static_cast<float>(a->x()), static_cast<float>(a->y()) - 6);
      const ImVec2 pb(static_cast<float>(b->x()), static_cast<float>(b->y()) - 6);
      const ImVec2 ta((pa.x + pb.x) / 2 - sz.x / 2, pa.y - sz.y - 3);
      const PxRect r{std::min<double>(pa.x, ta.x) - 1, ta.y - 1, std::max<double>(pb.x, ta.x + sz.x) + 1, pa.y + 5};
      bool clear = r[0] >= vp.x && r[2] <= vp.x + vp.width && r[1] >= vp.y && r[3] <= vp.y + vp.height;
      for (const LabelLayout::Placed& p : layout_.placed()) clear = clear && !Overlap(r, p.rect);
      if (!clear) continue;
      layout_.Block("grid_scale", text, r);
      const ImU32 col = IM_COL32(200, 200, 206, 255);
      dl->AddLine(pa, pb, col, 1.5f);
      dl->AddLine(ImVec2(pa.x, pa.y - 4), ImVec2(pa.x, pa.y + 4), col, 1.5f);
      dl->AddLine(ImVec2(pb.x, pb.y - 4), ImVec2(pb.x, pb.y + 4), col, 1.5f);
      Outlined(dl, ta, col, text);
      break;
    }
  }
  dl->PopClipRect();
}

void App::DrawJointNames(ImDrawList* dl) {
  const Viewport& vp = frame_.view;
  if (view_.names) {
    const ImU32 col = IM_COL32(255, 255, 255, 255);
    // At its preferred spot beside the joint or link when that is free, else the nearest free one.
    auto name = [&](const Eigen::Vector2d& p_world, double z, const char* text, double dx_px, double dy_px) {
      const auto px = frame_.camera.Project(vp, {p_world.x(), p_world.y(), z});
      if (!px) return;
      const ImVec2 sz = ImGui::CalcTextSize(text);
      std::vector<Eigen::Vector2d> offsets{{dx_px - sz.x / 2, dy_px - sz.y / 2}};
      for (const Eigen::Vector2d& o : LabelLayout::Around(sz.x, sz.y, 10)) offsets.push_back(o);
      const Eigen::Vector2d at = layout_.Place("name", text, *px, sz.x, sz.y, offsets, 1.0);
      Outlined(dl, ImVec2(static_cast<float>(at.x()), static_cast<float>(at.y())), col, text);
    };
    char buf[48];
    for (const auto& sp : session_.sides()) {
      const Side& s = *sp;
      const engine::StepOutput& st = s.snap.step;
      const double z = kLinkZ + 2 * kLinkHeight;
      const mech::LinkagePoints jp = mech::JointPoints(s.snap.params.linkage, Configuration(st));
      const Eigen::Vector2d e = s.offset + st.p_WE;
      if (mech::IsSerial(s.params.linkage)) {
        const Eigen::Vector2d a = s.offset;
        const Eigen::Vector2d b = s.offset + jp.elbow[0];
        std::snprintf(buf, sizeof buf, "A1  theta1 %.1f deg", st.q.x() * kDegPerRad);
        name(a, z, buf, 0, -22);
        std::snprintf(buf, sizeof buf, "B  theta2 %.1f deg", st.q.y() * kDegPerRad);
        name(b, z, buf, 0, 20);
        name(e, z, "E", 16, -16);
        name((a + b) / 2, z, "L1", 0, -14);
        name((b + e) / 2, z, "L2", 0, -14);
      } else {
        const Eigen::Vector2d a1 = s.offset + jp.base[0], a2 = s.offset + jp.base[1];
        const Eigen::Vector2d b1 = s.offset + jp.elbow[0], b2 = s.offset + jp.elbow[1];
        std::snprintf(buf, sizeof buf, "A1 theta1 %.0f deg", st.q.x() * kDegPerRad);
        name(a1, z, buf, -44, 18);
        std::snprintf(buf, sizeof buf, "A2 theta2 %.0f deg", st.q.y() * kDegPerRad);
        name(a2, z, buf, 44, 18);
        name(b1, z, "B1", -16, 0);
        name(b2, z, "B2", 16, 0);
        name(e, z, "E", 0, -18);
        name((a1 + a2) / 2, z, "L0", 0, 14);
        name((a1 + b1) / 2, z, "L1", -12, 0);
        name((a2 + b2) / 2, z, "L2", 12, 0);
        name((b1 + e) / 2, z, "L3", -12, -8);
        name((b2 + e) / 2, z, "L4", 12, -8);
      }
    }
  }
}

}  // namespace kinhaptics::gui
