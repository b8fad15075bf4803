// The view's text placement (label_layout.h).
#include "label_layout.h"

#include <algorithm>
#include <limits>

namespace kinhaptics::gui {

void LabelLayout::Reset(const PxRect& view) {
  view_ = view;
  placed_.clear();
  crowded_ = 0;
}

void LabelLayout::Block(const std::string& kind, const std::string& text, const PxRect& rect) {
  placed_.push_back({kind, text, rect});
}

std::vector<Eigen::Vector2d> LabelLayout::Around(double w, double h, double gap) {
  std::vector<Eigen::Vector2d> out;
  for (double k : {1.0, 2.0, 3.5}) {
    const double g = gap * k;
    out.push_back({g, -h / 2});       // right
    out.push_back({-g - w, -h / 2});  // left
    out.push_back({-w / 2, -g - h});  // above
    out.push_back({-w / 2, g});       // below
    out.push_back({g, -g - h});       // above right
    out.push_back({-g - w, -g - h});  // above left
    out.push_back({g, g});            // below right
    out.push_back({-g - w, g});       // below left
  }
  return out;
}

Eigen::Vector2d LabelLayout::Place(const std::string& kind, const std::string& text, const Eigen::Vector2d& anchor,
                                   double w, double h, const std::vector<Eigen::Vector2d>& offsets, double pad) {
  Eigen::Vector2d best = anchor + (offsets.empty() ? Eigen::Vector2d::Zero() : offsets.front());
  double best_cost = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& o : offsets) {
    const Eigen::Vector2d at = anchor + o;
    const PxRect r{at.x() - pad, at.y() - pad, at.x() + w + pad, at.y() + h + pad};
    double cost = 0;
    // Outside the view counts as much as its area outside.
    const double inside = OverlapArea(r, view_);
    cost += (r[2] - r[0]) * (r[3] - r[1]) - inside;
    for (const Placed& p : placed_) cost += OverlapArea(r, p.rect);
    if (cost < best_cost) {
      best_cost = cost;
      best = at;
      if (cost <= 0) break;
    }
  }
  if (best_cost > 0) ++crowded_;
  placed_.push_back({kind, text, {best.x() - pad, best.y() - pad, best.x() + w + pad, best.y() + h + pad}});
  return best;
}

}  // namespace kinhaptics::gui
