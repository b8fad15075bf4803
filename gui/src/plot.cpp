// Line plots with axes for the panels (see plot.h).
#include "plot.h"

#include <imgui.h>

#include <algorithm>
#include <cstdio>

namespace kinhaptics::gui {

void PlotWithAxes(const char* id, std::span<const float> ys, const PlotAxes& ax, std::span<const PlotMark> marks) {
  ImGui::PushID(id);
  ImGui::TextUnformatted(ax.title);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const float width = ImGui::GetContentRegionAvail().x;
  const float line_h = ImGui::GetTextLineHeight();
  char buf[32];
  // Room for the y tick values on the left and the x tick values and the x axis name below.
  float left = 0;
  for (int i = 0; i < ax.y_ticks; ++i) {
    const double v = ax.y_min + (ax.y_max - ax.y_min) * i / std::max(1, ax.y_ticks - 1);
    std::snprintf(buf, sizeof buf, ax.y_format, v);
    left = std::max(left, ImGui::CalcTextSize(buf).x);
  }
  left += 6;
  const float right = 8;  // half a tick label past the last x tick
  const ImVec2 a(origin.x + left, origin.y + 4);
  const ImVec2 b(origin.x + width - right, origin.y + ax.height_px - 2 * line_h - 6);
  dl->AddRectFilled(a, b, IM_COL32(18, 20, 26, 255));
  dl->AddRect(a, b, IM_COL32(120, 122, 130, 255));
  auto px = [&](double x) { return a.x + (b.x - a.x) * static_cast<float>((x - ax.x_min) / (ax.x_max - ax.x_min)); };
  auto py = [&](double y) {
    return b.y -
           (b.y - a.y) * static_cast<float>((std::clamp(y, ax.y_min, ax.y_max) - ax.y_min) / (ax.y_max - ax.y_min));
  };
  const ImU32 text = IM_COL32(200, 200, 206, 255);
  for (int i = 0; i < ax.y_ticks; ++i) {
    const double v = ax.y_min + (ax.y_max - ax.y_min) * i / std::max(1, ax.y_ticks - 1);
    const float y = py(v);
    dl->AddLine(ImVec2(a.x - 3, y), ImVec2(b.x, y), i == 0 ? IM_COL32(120, 122, 130, 255) : IM_COL32(50, 52, 60, 255));
    std::snprintf(buf, sizeof buf, ax.y_format, v);
    const ImVec2 sz = ImGui::CalcTextSize(buf);
    dl->AddText(ImVec2(a.x - 5 - sz.x, y - sz.y / 2), text, buf);
  }
  for (int i = 0; i < ax.x_ticks; ++i) {
    const double v = ax.x_min + (ax.x_max - ax.x_min) * i / std::max(1, ax.x_ticks - 1);
    const float x = px(v);
    dl->AddLine(ImVec2(x, b.y), ImVec2(x, b.y + 3), IM_COL32(120, 122, 130, 255));
    std::snprintf(buf, sizeof buf, ax.x_format, v);
    const ImVec2 sz = ImGui::CalcTextSize(buf);
    const float tx = std::clamp(x - sz.x / 2, origin.x, origin.x + width - sz.x);
    dl->AddText(ImVec2(tx, b.y + 4), text, buf);
  }
  {
    const ImVec2 sz = ImGui::CalcTextSize(ax.x_name);
    dl->AddText(ImVec2((a.x + b.x) / 2 - sz.x / 2, b.y + 4 + line_h), text, ax.x_name);
  }
  for (const PlotMark& m : marks) {
    if (m.x < ax.x_min || m.x > ax.x_max) continue;
    const float x = px(m.x);
    if (m.dashed) {
      for (float y = a.y; y < b.y; y += 8) dl->AddLine(ImVec2(x, y), ImVec2(x, std::min(b.y, y + 4)), m.colour, 1.f);
    } else {
      dl->AddLine(ImVec2(x, a.y), ImVec2(x, b.y), m.colour, 2.f);
    }
    if (m.label != nullptr) {
      const ImVec2 sz = ImGui::CalcTextSize(m.label);
      dl->AddText(ImVec2(std::min(x + 3, b.x - sz.x), b.y - sz.y - 2), m.colour, m.label);
    }
  }
  const int n = static_cast<int>(ys.size());
  for (int i = 0; i + 1 < n; ++i) {
    const double x0 = ax.x_min + (ax.x_max - ax.x_min) * i / (n - 1);
    const double x1 = ax.x_min + (ax.x_max - ax.x_min) * (i + 1) / (n - 1);
    dl->AddLine(ImVec2(px(x0), py(ys[static_cast<std::size_t>(i)])),
                ImVec2(px(x1), py(ys[static_cast<std::size_t>(i + 1)])), IM_COL32(120, 200, 255, 255), 2.f);
  }
  ImGui::Dummy(ImVec2(width, ax.height_px));
  ImGui::PopID();
}

}  // namespace kinhaptics::gui
