// Tests gui/src/label_layout.cpp: a label goes to the first of its spots clear of what is placed and inside
// the view; when none is, to the one that overlaps least, counted.
#include "label_layout.h"

#include <gtest/gtest.h>

namespace kinhaptics::gui {
namespace {

TEST(LabelLayoutTest, ASecondLabelAtTheSamePointMovesToAFreeSpot) {
  LabelLayout l;
  l.Reset({0, 0, 400, 300});
  const auto around = LabelLayout::Around(60, 14, 8);
  const Eigen::Vector2d a = l.Place("label", "first", {200, 150}, 60, 14, around);
  const Eigen::Vector2d b = l.Place("label", "second", {200, 150}, 60, 14, around);
  ASSERT_EQ(l.placed().size(), 2u);
  EXPECT_FALSE(Overlap(l.placed()[0].rect, l.placed()[1].rect));
  EXPECT_NE(a, b);
  EXPECT_EQ(l.crowded(), 0);
}

TEST(LabelLayoutTest, BlockedRectanglesAndTheViewEdgeAreKeptOff) {
  LabelLayout l;
  l.Reset({0, 0, 400, 300});
  l.Block("legend", "box", {150, 100, 400, 300});  // the whole lower right
  // Near the view's right edge and over the legend: only spots up and to the left are free.
  l.Place("label", "x", {390, 120}, 60, 14, LabelLayout::Around(60, 14, 8));
  const PxRect r = l.placed().back().rect;
  EXPECT_FALSE(Overlap(r, l.placed()[0].rect));
  EXPECT_GE(r[0], 0);
  EXPECT_LE(r[2], 400);
  EXPECT_GE(r[1], 0);
  EXPECT_EQ(l.crowded(), 0);
}

TEST(LabelLayoutTest, NoFreeSpotIsCounted) {
  LabelLayout l;
  l.Reset({0, 0, 100, 100});
  l.Block("legend", "everything", {0, 0, 100, 100});
  l.Place("label", "x", {50, 50}, 20, 10, LabelLayout::Around(20, 10, 4));
  EXPECT_EQ(l.crowded(), 1);
}

}  // namespace
}  // namespace kinhaptics::gui
