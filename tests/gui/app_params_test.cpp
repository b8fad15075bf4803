// Tests App::SetParameter, the path every slider, text field and script `set` takes: an invalid value comes
// back as one line in the user's own terms (field and value as typed) and changes nothing.
#include <gtest/gtest.h>
#include <imgui.h>

#include "app.h"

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

TEST_F(AppParamsTest, JointLimitsAreCheckedInTheDegreesTyped) {
  const auto e = app_->SetParameter("serial.limit1_deg", "90,-90");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(*e, "serial.limit1_deg: expected MIN < MAX, at most 360 degrees apart, got '90,-90'");
  EXPECT_TRUE(app_->SetParameter("serial.limit1_deg", "-200,200").has_value());
  EXPECT_TRUE(app_->SetParameter("serial.limit1_deg", "nan,10").has_value());
  EXPECT_FALSE(app_->SetParameter("serial.limit1_deg", "-60,60").has_value());
  EXPECT_FALSE(app_->SetParameter("serial.limit1_deg", "off").has_value());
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

}  // namespace
}  // namespace kinhaptics::gui
