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
}

}  // namespace
}  // namespace kinhaptics::haptics
