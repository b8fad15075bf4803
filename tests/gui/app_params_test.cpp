// Tests App::SetParameter, the path every slider, text field and script `set` takes: an invalid value comes
// back as one line in the user's own terms (field and value as typed) and changes nothing.
#include <gtest/gtest.h>
#include <imgui.h>

#include <charconv>
#include <cmath>

#include "app.h"
#include "kinhaptics/scenes/params.h"
#include "param_widgets.h"
#include "script.h"

namespace kinhaptics::gui {
namespace {

class AppParamsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;
    io.DisplaySize = ImVec2(1600, 900);
    unsigned char* pixels = nullptr;
    int w = 0, h = 0;
    io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);
    AppOptions o;
    o.start_servo_threads = false;
    o.probe_stylus = false;
    o.use_mouse = false;
    o.results_path = "/dev/null";
    app_ = std::make_unique<App>(o);
  }
  void TearDown() override {
    app_.reset();
    ImGui::DestroyContext();
  }
  std::unique_ptr<App> app_;
};

// A joint's stops by their key take radians; what the key refuses it says in the unit typed.
TEST_F(AppParamsTest, JointLimitsAreCheckedInTheRadiansTyped) {
  const auto e = app_->SetParameter("serial.theta1_limits", "1.5,-1.5");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(*e, "serial.theta1_limits needs min < max, got min 1.5 and max -1.5");
  EXPECT_TRUE(app_->SetParameter("serial.theta1_limits", "-4,4").has_value());
  EXPECT_TRUE(app_->SetParameter("serial.theta1_limits", "nan,0.2").has_value());
  EXPECT_FALSE(app_->SetParameter("serial.theta1_limits", "-1,1").has_value());
  EXPECT_FALSE(app_->SetParameter("serial.theta1_limits", "off").has_value());
}

TEST_F(AppParamsTest, InvalidValuesNameTheFieldAndChangeNothing) {
  EXPECT_NE(app_->SetParameter("serial.l1", "-1").value_or("").find("serial.l1"), std::string::npos);
  EXPECT_NE(app_->SetParameter("serial.l1", "1e12").value_or("").find("at most 10 [m]"), std::string::npos);
  EXPECT_NE(app_->SetParameter("fivebar.l0", "5").value_or("").find("cannot assemble"), std::string::npos);
  EXPECT_NE(app_->SetParameter("serial.l1", "abc").value_or("").find("expected a number, got 'abc'"),
            std::string::npos);
  EXPECT_TRUE(app_->SetParameter("nonsense", "1").has_value());
  EXPECT_TRUE(app_->SetParameter("device.stylus", "fivebar").has_value());  // no stylus in this run
  EXPECT_FALSE(app_->SetParameter("serial.l1", "0.25").has_value());
}

std::string Text(double v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);  // the shortest text that reads back as v
}

// A value of row other than the linkage's current one, as a script writes it, and set into *want.
std::string SampleText(const scenes::ParamRow& row, engine::SimulationParams* want) {
  switch (row.type) {
    case scenes::ParamType::kNumber: {
      double& v = scenes::NumberOf(row, *want);
      v = v > 0 ? v * 1.25 : 0.001;
      return Text(v);
    }
    case scenes::ParamType::kMasses: {
      std::string s;
      for (int i = 0; i < scenes::ParamCount(row); ++i) {
        scenes::NumberOf(row, *want, i) = 0.0625 + 0.015625 * i;  // exact in decimal and binary
        s += (i > 0 ? "," : "") + Text(0.0625 + 0.015625 * i);
      }
      return s;
    }
    case scenes::ParamType::kLimits:
      scenes::LimitOf(row, *want) = {true, -1.0, 1.25};
      return "[-1.0,1.25]";
    case scenes::ParamType::kChoice: {
      const int other = (scenes::ChoiceOf(row, *want) + 1) % static_cast<int>(row.choices.size());
      row.set_choice(*want, other);
      return std::string(row.choices[static_cast<std::size_t>(other)]);
    }
  }
  return {};
}

// Every row of the parameter table sets from a script line `set KEY VALUE [MECH]` under its scene key, on the
// linkage it belongs to (a simulation.* key on both, or the one named), and nothing else changes.
TEST_F(AppParamsTest, EveryTableRowSetsFromAScriptUnderItsSceneKey) {
  for (const scenes::ParamRow& row : scenes::ParamTable()) {
    for (int named : {-1, kSerial, kFiveBar}) {
      if (row.scope != scenes::ParamScope::kBoth && named >= 0) continue;
      if (row.key == "simulation.behaviour" && named < 0) continue;  // done per linkage below
      const int m = row.scope == scenes::ParamScope::kFiveBar ? kFiveBar : named < 0 ? kSerial : named;
      const engine::SimulationParams before_other = app_->params(1 - m);
      engine::SimulationParams want = app_->params(m);
      std::string line = "set " + std::string(row.key) + " " + SampleText(row, &want);
      if (named >= 0) line += named == kSerial ? " serial" : " fivebar";
      const auto steps = ParseScript(line + "\n", "t.script");
      ASSERT_EQ(steps.size(), 1u);
      ASSERT_EQ(steps[0].verb, ScriptVerb::kSet);
      const auto err = app_->SetParameter(steps[0].text, steps[0].value, steps[0].mechanism);
      ASSERT_FALSE(err.has_value()) << line << ": " << *err;
      const engine::SimulationParams& got = app_->params(m);
      switch (row.type) {
        case scenes::ParamType::kNumber:
          EXPECT_DOUBLE_EQ(scenes::NumberOf(row, got), scenes::NumberOf(row, want)) << line;
          break;
        case scenes::ParamType::kMasses:
          for (int i = 0; i < scenes::ParamCount(row); ++i) {
            EXPECT_EQ(scenes::NumberOf(row, got, i), scenes::NumberOf(row, want, i)) << line;
          }
          break;
        case scenes::ParamType::kLimits:
          EXPECT_TRUE(scenes::LimitOf(row, got).enabled) << line;
          EXPECT_EQ(scenes::LimitOf(row, got).min, -1.0) << line;
          EXPECT_EQ(scenes::LimitOf(row, got).max, 1.25) << line;
          break;
        case scenes::ParamType::kChoice:
          EXPECT_EQ(scenes::ChoiceOf(row, got), scenes::ChoiceOf(row, want)) << line;
          break;
      }
      if (row.scope == scenes::ParamScope::kBoth && named < 0) {
        EXPECT_EQ(app_->params(1 - m).coupler.stiffness, got.coupler.stiffness) << line << ": both linkages";
      } else if (row.scope == scenes::ParamScope::kBoth) {
        // One linkage named: the other keeps its value (the GUI's tabs each have their own).
        engine::SimulationParams other = app_->params(1 - m);
        EXPECT_EQ(other.coupler.stiffness, before_other.coupler.stiffness) << line;
        EXPECT_EQ(other.friction.c, before_other.friction.c) << line;
        EXPECT_EQ(other.rendering, before_other.rendering) << line;
        EXPECT_EQ(other.behaviour, before_other.behaviour) << line;
      }
    }
  }
  EXPECT_FALSE(app_->SetParameter("simulation.behaviour", "kinematic").has_value());
  EXPECT_FALSE(app_->SetParameter("simulation.behaviour", "dynamic", kFiveBar).has_value());
  EXPECT_EQ(app_->params(kFiveBar).behaviour, engine::Behaviour::kDynamic);
  EXPECT_EQ(app_->params(kSerial).behaviour, engine::Behaviour::kKinematic);
  // A linkage's own key names no other linkage.
  EXPECT_NE(app_->SetParameter("serial.l1", "0.2", kFiveBar).value_or("").find("a parameter of the serial arm"),
            std::string::npos);
  // Values in the scene's unit: radians for stops, an error that names the key.
  EXPECT_EQ(app_->SetParameter("serial.theta1_limits", "1,-1").value_or(""),
            "serial.theta1_limits needs min < max, got min 1 and max -1");
}

// The names before the table are refused with the key that replaced them, and change nothing.
TEST_F(AppParamsTest, OldNamesAreRefusedNamingTheirKey) {
  const double serial_k = app_->params(kSerial).coupler.stiffness;
  EXPECT_EQ(app_->SetParameter("serial.K", "1500").value_or(""),
            "'serial.K' is no longer a key: use 'simulation.coupler.stiffness VALUE serial'");
  EXPECT_EQ(app_->params(kSerial).coupler.stiffness, serial_k);
  const double margin = std::get<mechanisms::FiveBar>(app_->params(kFiveBar).linkage).limit_margin;
  EXPECT_EQ(app_->SetParameter("fivebar.margin_deg", "10").value_or(""),
            "'fivebar.margin_deg' is no longer a key: use 'fivebar.limit_margin VALUE_IN_RADIANS'");
  EXPECT_EQ(std::get<mechanisms::FiveBar>(app_->params(kFiveBar).linkage).limit_margin, margin);
  EXPECT_EQ(app_->SetParameter("fivebar.limit2_deg", "-90,90").value_or(""),
            "'fivebar.limit2_deg' is no longer a key: use 'fivebar.theta2_limits VALUE_IN_RADIANS'");
}

// Every row shows in the panels (a widget noted under the row's key), on the tab of each linkage it has.
TEST_F(AppParamsTest, EveryTableRowShowsInThePanelsUnderItsSceneKey) {
  app_->SetScript(ParseScript("panels open\npanels serial\nframes 3\npanels open\npanels fivebar\nframes 3\n", "t"));
  for (int f = 0; f < 12 && !app_->ScriptDone(); ++f) {
    ImGui::NewFrame();
    app_->BuildFrame(0.05 * f);
    ImGui::Render();
  }
  EXPECT_TRUE(app_->ScriptDone());
  const auto& shown = ShownParams();
  for (const scenes::ParamRow& row : scenes::ParamTable()) {
    for (int i = 0; i < scenes::ParamCount(row); ++i) {
      const std::string field = ParamField(row, i);
      EXPECT_TRUE(shown.count(field)) << field << " is not shown in the GUI";
    }
  }
}

}  // namespace
}  // namespace kinhaptics::gui
