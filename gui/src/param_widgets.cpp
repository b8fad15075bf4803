// ParamSlider: one widget per row of the parameter table.
#include "param_widgets.h"

#include <imgui.h>

namespace kinhaptics::gui {
namespace {

std::set<std::string, std::less<>>& Shown() {
  static std::set<std::string, std::less<>> shown;
  return shown;
}

void NoteShown(const scenes::ParamRow& row, int index) {
  // Allocates only the first time a key is drawn.
  if (row.type != scenes::ParamType::kMasses && Shown().find(row.key) != Shown().end()) return;
  std::string field = ParamField(row, index);
  if (Shown().find(field) == Shown().end()) Shown().insert(std::move(field));
}

// The widget's unit: the last [...] of its label ("l1 [mm]"), or [deg] for a limit's range (its DragFloat2).
std::string WidgetUnit(const scenes::ParamRow& row) {
  if (row.type == scenes::ParamType::kLimits) return "deg";
  const std::string label = row.gui.label != nullptr ? row.gui.label : "";
  const std::size_t open = label.rfind('['), close = label.rfind(']');
  if (open == std::string::npos || close == std::string::npos || close < open) return {};
  return label.substr(open + 1, close - open - 1);
}

// The scene key, in the unit the widget shows; and the scene file's unit when the widget shows another one
// (the five-bar's limit margin is set in degrees here, in radians in the file).
void KeyTooltip(const scenes::ParamRow& row, int index) {
  if (!ImGui::IsItemHovered()) return;
  const std::string field = ParamField(row, index);
  const std::string file_unit(row.unit);
  const std::string shown = WidgetUnit(row);
  if (shown.empty() || shown == file_unit) {
    ImGui::SetTooltip("%s [%s]", field.c_str(), file_unit.c_str());
  } else {
    ImGui::SetTooltip("%s, shown in [%s] (the scene file and `set` take [%s])", field.c_str(), shown.c_str(),
                      file_unit.c_str());
  }
}

}  // namespace

std::string ParamField(const scenes::ParamRow& row, int index) {
  std::string s(row.key);
  if (row.type == scenes::ParamType::kMasses) {
    s += "[";
    s += std::to_string(index);
    s += "]";
  }
  return s;
}

const std::set<std::string, std::less<>>& ShownParams() { return Shown(); }

bool ParamSlider(const scenes::ParamRow& row, engine::SimulationParams& p, int index) {
  NoteShown(row, index);
  const scenes::ParamGui& g = row.gui;
  bool changed = false;
  switch (row.type) {
    case scenes::ParamType::kNumber:
    case scenes::ParamType::kMasses: {
      double& v = scenes::NumberOf(row, p, index);
      std::string label = g.label;  // "mass %d" takes the link number
      if (const std::size_t at = label.find("%d"); at != std::string::npos)
        label.replace(at, 2, std::to_string(index + 1));
      float f = static_cast<float>(v * g.scale);
      // A row that is not editable is shown as a disabled slider at its value.
      ImGui::BeginDisabled(!g.editable);
      if (ImGui::SliderFloat(label.c_str(), &f, static_cast<float>(g.min), static_cast<float>(g.max), g.format) &&
          g.editable) {
        v = f / g.scale;
        changed = true;
      }
      ImGui::EndDisabled();
      break;
    }
    case scenes::ParamType::kLimits: {
      mechanisms::JointLimit& lim = scenes::LimitOf(row, p);
      bool on = lim.enabled;
      if (ImGui::Checkbox(g.label, &on)) {
        lim.enabled = on;
        changed = true;
      }
      KeyTooltip(row, index);
      float range[2] = {static_cast<float>(lim.min * g.scale), static_cast<float>(lim.max * g.scale)};
      if (on && ImGui::DragFloat2("min, max [deg]", range, 0.5f, static_cast<float>(g.min), static_cast<float>(g.max),
                                  g.format)) {
        lim.min = range[0] / g.scale;
        lim.max = range[1] / g.scale;
        changed = true;
      }
      break;
    }
    case scenes::ParamType::kChoice: {
      int current = scenes::ChoiceOf(row, p);
      const int n = static_cast<int>(row.choices.size());
      if (n == 2) {
        for (int i = 0; i < n; ++i) {
          if (i > 0) ImGui::SameLine();
          const std::string word(row.choices[static_cast<std::size_t>(i)]);
          if (ImGui::RadioButton(word.c_str(), &current, i)) changed = true;
          KeyTooltip(row, index);
        }
      } else {
        auto name = [](void* data, int i, const char** out) {
          const auto* r = static_cast<const scenes::ParamRow*>(data);
          *out = r->choices[static_cast<std::size_t>(i)].data();  // the words are literals: NUL-terminated
          return true;
        };
        changed = ImGui::Combo(g.label, &current, name, const_cast<scenes::ParamRow*>(&row), n);
      }
      if (changed) row.set_choice(p, current);
      break;
    }
  }
  if (row.type != scenes::ParamType::kLimits && row.type != scenes::ParamType::kChoice) KeyTooltip(row, index);
  if (row.type == scenes::ParamType::kChoice && row.choices.size() != 2) KeyTooltip(row, index);
  return changed;
}

}  // namespace kinhaptics::gui
