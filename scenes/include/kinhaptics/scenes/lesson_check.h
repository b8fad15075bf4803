#pragma once
/// The lesson checker (`kinhaptics check`): proves or refutes each study case's claim (paper 4.3) with the
/// aspect queries of mechanisms/ on a workspace map of the case's mechanism, obstacles included.
///   smooth:      origin and target lie in one aspect of the start mode (a path exists, avoiding the
///                obstacles); evidence: the lowest definer of the best path (the largest lowest definer over
///                all paths in that aspect, the widest path on the map's cells).
///   close:       origin and target lie in one aspect of the start mode, yet every path's lowest definer is
///                below f1 (every way passes through the friction zone); evidence: that best lowest definer.
///   mode_change: no path in the start mode from the origin to the target; after the change (at the origin
///                or the named waypoint, reached in the start mode) a path to the target in the new mode.
/// Paths run in one aspect (singularity-free, within the stops; five-bar: in the mode's assembly mode).

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "kinhaptics/scenes/scene.h"

namespace kinhaptics::mechanisms {
struct WorkspaceMap;
}

namespace kinhaptics::scenes {

/// Cells per side of the workspace maps the checker queries (about 2 mm for the default geometries).
inline constexpr int kCheckGrid = 360;

struct CaseCheck {
  std::string mechanism;  ///< "serial" | "fivebar"
  std::string name;       ///< the case's name
  std::string claim;      ///< "smooth" | "close" | "mode_change" | "none"
  bool holds = true;      ///< the claim is proved (a case without a claim holds)
  std::string evidence;   ///< one line: why it holds, or what is wrong
};

/// Checks one case of the scene. Allocates (maps of kCheckGrid cells); never throws for a valid scene.
CaseCheck CheckCase(const Scene& scene, const StudyCase& c);

/// Checks cases of one scene in turn, as CheckCase does, computing each mechanism's map once, for its first
/// case, and each map cell's definer in a mode once, for the first path that needs it: both depend on the
/// scene's setup of the mechanism only, which all its cases share (a lesson of a thousand cases then costs a
/// thousand queries, not a thousand maps). The scene must outlive it.
inline constexpr int kModeKeys = 16;  ///< sign combinations of a mode (posture, working mode, assembly mode)
class LessonChecker {
 public:
  explicit LessonChecker(const Scene& scene);
  ~LessonChecker();
  LessonChecker(const LessonChecker&) = delete;
  LessonChecker& operator=(const LessonChecker&) = delete;
  CaseCheck Check(const StudyCase& c);

 private:
  const Scene& scene_;
  std::array<std::unique_ptr<mechanisms::WorkspaceMap>, 2> maps_;  // serial, five-bar; computed when first needed
  // Per mechanism and mode (its signs, kModeKeys of them), the map cells' definers, computed as paths need them.
  std::array<std::array<std::vector<double>, kModeKeys>, 2> definers_;
};

/// Checks every case of the scene, in file order.
std::vector<CaseCheck> CheckScene(const Scene& scene);
/// "fivebar/close: close holds: ..." or "fivebar/close: close FAILS: ...".
std::string ToString(const CaseCheck& c);

}  // namespace kinhaptics::scenes
