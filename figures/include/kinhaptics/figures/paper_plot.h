#pragma once
// The paper's figures that are curves and drawings rather than maps, what `kinhaptics plot limit-index |
// friction | working-modes | assembly` write: the joint-limit index against the joint angle (Fig. 3), the
// friction force against the boundary definer (Fig. 11), the five-bar in its four working modes at one
// end-effector point (Fig. 5) and in its two assembly modes at one pair of actuated angles (Fig. 6). Each is
// written as PNG, SVG or PDF by the output's extension (figure.h); sizes in figure units (pixels in a PNG,
// points in SVG and PDF): kPaperPlotWidth x kPaperPlotHeight, the working modes' 2 x 2 panels 670 x 728.
//
//   LimitIndexPlot plot{{true, -1.5708, 1.5708}, 0.15};
//   if (auto fault = Check(plot)) ...                        // fault->field "margin", fault->what
//   if (auto e = WriteLimitIndexFigure(plot, "fig3.png")) ... // "margin: ..." or "fig3.png: cannot write ..."
#include <Eigen/Core>
#include <optional>
#include <string>

#include "kinhaptics/figures/figure.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/friction.h"
#include "kinhaptics/mechanisms/joint_limits.h"

namespace kinhaptics::figures {

inline constexpr double kPaperPlotWidth = 640, kPaperPlotHeight = 420;  ///< [figure units]

/// Fig. 3: index = clamp(1 - dist / w, 0, 1), dist = min(theta - min, max - theta), against the joint angle
/// theta over the stops' range and a quarter of it either side, with the boundary definer 1 - index, the
/// stops, the margin and the region beyond the stops shaded.
struct LimitIndexPlot {
  mechanisms::JointLimit stops;  ///< [rad]: ValidateJointLimit's rules (`enabled` is not read: drawn limited)
  double margin = 0;             ///< w [rad]: 0 < w <= (max - min) / 2
};
std::optional<PlotArgFault> Check(const LimitIndexPlot& plot);

/// Fig. 11: F(d) = 0 above f1, c (f1 - d) / (f1 - f2) between, c at and below f2 (mechanisms/friction.h),
/// against d in [0, 1], f1 and f2 marked, the definer's cue colour as a band along the bottom.
struct FrictionPlot {
  mechanisms::FrictionLaw law;  ///< c [N], f1, f2 [-]: mechanisms::Validate's rules
};
std::optional<PlotArgFault> Check(const FrictionPlot& plot);

/// Fig. 6: the five-bar drawn in both assembly modes (sign sin(theta4 - theta3) = +1 and -1, the two
/// direct solutions) for the same actuated angles, side by side in one square view of the world frame, each
/// captioned with its index_a.
struct AssemblyPlot {
  mechanisms::FiveBar five_bar;                     ///< lengths [m]: mechanisms::Validate's rules
  Eigen::Vector2d theta = Eigen::Vector2d::Zero();  ///< actuated angles theta1, theta2 [rad]; both modes assemble
};
std::optional<PlotArgFault> Check(const AssemblyPlot& plot);

/// Fig. 5: the five-bar drawn in its four working modes (kWorkingModes order, the four inverse solutions)
/// for the same end-effector point, 2 x 2 panels in one square view of the world frame, each captioned with
/// its mode, index_a and index_b.
struct WorkingModesPlot {
  mechanisms::FiveBar five_bar;                   ///< lengths [m]: mechanisms::Validate's rules
  Eigen::Vector2d p_W = Eigen::Vector2d::Zero();  ///< the end-effector point P in the world frame [m]; every leg
                                                  ///< reaches it
};
std::optional<PlotArgFault> Check(const WorkingModesPlot& plot);

/// Checks the arguments (ToString of the fault when bad), draws and writes the figure to path (format by
/// extension; the reason when it cannot be written). size (optional) receives the figure's size.
std::optional<std::string> WriteLimitIndexFigure(const LimitIndexPlot& plot, const std::string& path,
                                                 FigureSize* size = nullptr);
std::optional<std::string> WriteFrictionFigure(const FrictionPlot& plot, const std::string& path,
                                               FigureSize* size = nullptr);
std::optional<std::string> WriteAssemblyFigure(const AssemblyPlot& plot, const std::string& path,
                                               FigureSize* size = nullptr);
std::optional<std::string> WriteWorkingModesFigure(const WorkingModesPlot& plot, const std::string& path,
                                                   FigureSize* size = nullptr);

}  // namespace kinhaptics::figures
