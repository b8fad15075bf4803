#pragma once
// Where the view's text goes: every label, banner and legend box of a frame is placed through one
// LabelLayout, which keeps the rectangles placed so far and puts each new label at the first of its
// candidate spots that overlaps none of them and lies inside the view (else at the spot that overlaps least,
// counted in the status JSON). No ImGui here: the App measures and draws, this only decides; the status
// JSON lists every rectangle so that a test can check that nothing overlaps.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <string>
#include <vector>

namespace kinhaptics::gui {

/// x0, y0, x1, y1 [px] on the framebuffer.
using PxRect = std::array<double, 4>;

inline bool Overlap(const PxRect& a, const PxRect& b) {
  return a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
}
inline double OverlapArea(const PxRect& a, const PxRect& b) {
  const double w = std::min(a[2], b[2]) - std::max(a[0], b[0]);
  const double h = std::min(a[3], b[3]) - std::max(a[1], b[1]);
  return w > 0 && h > 0 ? w * h : 0.0;
}

class LabelLayout {
 public:
  struct Placed {
    std::string kind;  ///< "banner", "legend", "label", ...
    std::string text;
    PxRect rect{};
  };

  /// A new frame: nothing placed, labels kept inside `view`.
  void Reset(const PxRect& view);
  /// Takes a rectangle as it is (a banner, a legend box, a panel): later labels keep off it.
  void Block(const std::string& kind, const std::string& text, const PxRect& rect);
  /// Places a w x h [px] label: its top-left corner at anchor + one of the offsets, the first whose
  /// rectangle (grown by `pad` [px]) is inside the view and clear of everything placed; else the one that
  /// overlaps least. Returns the top-left corner.
  Eigen::Vector2d Place(const std::string& kind, const std::string& text, const Eigen::Vector2d& anchor, double w,
                        double h, const std::vector<Eigen::Vector2d>& offsets, double pad = 1.0);
  /// Offsets around a point for a w x h label: right, left, above, below, then the diagonals, at `gap` [px],
  /// then the same at 2 and 3 times the gap.
  static std::vector<Eigen::Vector2d> Around(double w, double h, double gap);

  const std::vector<Placed>& placed() const { return placed_; }
  /// Labels that could not be placed clear of the others (drawn where they overlap least).
  int crowded() const { return crowded_; }

 private:
  PxRect view_{};
  std::vector<Placed> placed_;
  int crowded_ = 0;
};

}  // namespace kinhaptics::gui
