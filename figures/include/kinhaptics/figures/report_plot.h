#pragma once
/// `kinhaptics report --plot`: the report's figure (evaluation/report.h), drawn with figure.h.

#include <optional>
#include <string>
#include <vector>

#include "kinhaptics/evaluation/report.h"

namespace kinhaptics::figures {

/// Draws the reached trials' times, one facet per group (scene, mechanism, case, behaviour) with the
/// conditions side by side: dots (filled: feedback on, ring: off) in the device's colour, the median as a bar
/// and the quartiles as a box, and the group's tests. At most kPlotFacetsPerPage facets per page, four
/// across: a PDF gets one page each, a PNG or SVG writes page k > 1 to STEM-pK.EXT. `pages` (optional)
/// receives the files written. An error text on failure.
inline constexpr int kPlotFacetsPerPage = 12;
std::optional<std::string> WriteReportPlot(const evaluation::Report& report,
                                           const std::vector<evaluation::TrialResult>& rows, const std::string& path,
                                           std::vector<std::string>* pages = nullptr);

}  // namespace kinhaptics::figures
