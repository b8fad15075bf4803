#pragma once
/// The lesson checker (`kinhaptics check`): proves or refutes each study case's claim (paper 4.3) with the
/// aspect queries of mechanisms/ on a workspace map of the case's mechanism, obstacles included.
///   smooth:      origin and target lie in one aspect of the start mode (a path exists, avoiding the
///                obstacles), and the scripted path (origin, waypoints, target, sampled every 0.25 mm) stays
///                in that aspect with the active definer above f1 everywhere: no friction on the way. It also
///                needs a chain of map cells above f1 - 0.05, so that no case is both smooth and close.
///   close:       origin and target lie in one aspect of the start mode, both outside the friction zone
///                (definer above f1), the scripted path stays in the workspace and out of the obstacles, yet
///                every chain of map cells joining them has a lowest definer at most f1 - 0.05 (the margin
///                errs toward a path: the wall is not an artefact of the grid); evidence: the best such
///                lowest definer (the widest path on the map's cells) and where it is lowest.
/// The same rules as tests/scenes/default_scene_test.cpp. Work: one map per mechanism and one bottleneck tree
/// per mode and set of obstacles for the whole scene, then O(log cells) and the path's samples per case.
///   mode_change: no path in the start mode from the origin to the target; after the change (at the origin
///                or the named waypoint, reached in the start mode) a path to the target in the new mode.
/// Paths run in one aspect (singularity-free, within the stops; five-bar: in the mode's assembly mode).

#include <memory>
#include <string>
#include <vector>

#include "kinhaptics/scenes/scene.h"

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
/// Checks cases of one scene in turn, as CheckCase does, sharing what depends on the scene's setup only: each
/// mechanism's map, each mode's cell definers, each (mode, obstacles) bottleneck tree and the same-aspect
/// answers. The same verdicts and evidence, word for word, as a fresh CheckCase of each case. The scene must
/// outlive it.
class LessonChecker {
 public:
  explicit LessonChecker(const Scene& scene);
  ~LessonChecker();
  LessonChecker(const LessonChecker&) = delete;
  LessonChecker& operator=(const LessonChecker&) = delete;
  CaseCheck Check(const StudyCase& c);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Checks the cases given (of scene), in that order, sharing the maps and trees (two threads for many cases).
std::vector<CaseCheck> CheckCases(const Scene& scene, const std::vector<const StudyCase*>& cases);
/// Checks every case of the scene, in file order.
std::vector<CaseCheck> CheckScene(const Scene& scene);
/// "fivebar/close: close holds: ..." or "fivebar/close: close FAILS: ...".
std::string ToString(const CaseCheck& c);

}  // namespace kinhaptics::scenes
