// Tests device.cpp: the names of device kinds and error codes (what the GUI and messages show).
#include "kinhaptics/haptics/device.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace kinhaptics::haptics {
namespace {

TEST(DeviceTest, EveryErrorCodeHasItsOwnName) {
  std::set<std::string> names;
  for (int e = 0; e <= static_cast<int>(DeviceError::kOtherError); ++e) {
    const auto name = ToString(static_cast<DeviceError>(e));
    EXPECT_NE(name, "unknown") << e;
    names.emplace(name);
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(DeviceError::kOtherError) + 1);
}

TEST(DeviceTest, DeviceKindsAreNamedForTheCli) {
  EXPECT_EQ(ToString(DeviceKind::kMouse), "mouse");
  EXPECT_EQ(ToString(DeviceKind::kScripted), "scripted");
  EXPECT_EQ(ToString(DeviceKind::kStylus), "stylus");
  EXPECT_EQ(ToString(DeviceKind::kHaply), "haply");
}

TEST(DeviceTest, DeviceKindNamesParseBackAndNothingElseDoes) {
  for (const DeviceKind d : {DeviceKind::kMouse, DeviceKind::kScripted, DeviceKind::kStylus, DeviceKind::kHaply}) {
    DeviceKind back = DeviceKind::kMouse;
    EXPECT_TRUE(ParseDeviceKind(ToString(d), &back)) << ToString(d);
    EXPECT_EQ(back, d);
  }
  DeviceKind k = DeviceKind::kScripted;
  EXPECT_FALSE(ParseDeviceKind("Haply", &k));
  EXPECT_FALSE(ParseDeviceKind("", &k));
  EXPECT_FALSE(ParseDeviceKind("unknown", &k));
  EXPECT_EQ(k, DeviceKind::kScripted);
  EXPECT_TRUE(IsForceDevice(DeviceKind::kStylus));
  EXPECT_TRUE(IsForceDevice(DeviceKind::kHaply));
  EXPECT_FALSE(IsForceDevice(DeviceKind::kMouse));
  EXPECT_FALSE(IsForceDevice(DeviceKind::kScripted));
}

}  // namespace
}  // namespace kinhaptics::haptics
