#pragma once
// The player of GUI scripts (script.h): runs the parsed steps on a script clock, one call a frame, through a
// narrow interface to what a script moves (the pointer, the view, the panels, the scene and its parameters).
// No ImGui here: the App is one target (app.cpp), a test's fake another (tests/gui/script_player_test.cpp).
//
// Timeline. Each step is due at a time of its own on the script's timeline, not at the frame that happens to
// run it: a wait or a move lasts exactly its seconds from where the step before it was due, whatever the
// frame rate. The pointer's steps (hover, move, release, and the waits between them) are played ahead of the
// clock by the lookahead: each gives the target knots of the pointer's path at their own times (a move:
// its start and its end), which the App forwards to the mouse devices' clocks, so that the servo loop
// interpolates the same path tick for tick at 8 Hz or 60 Hz of graphics. Every other step (a key, a case, a
// mode, a parameter, a catch, whose point is the end-effector at that time) runs once the clock has reached
// its time, in the first frame after it; the timeline goes on from there (a late frame shifts what follows,
// it never squeezes a move). `frames N` and `panels tour` count frames and go on from the frame they end in.

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "kinhaptics/mechanisms/linkage.h"
#include "script.h"

namespace kinhaptics::gui {

/// The pointer a script moves in place of the mouse: over which mechanism, where in its W [m], pressed.
struct ScriptPointer {
  bool valid = false;
  int mechanism = -1;
  Eigen::Vector2d p_W = Eigen::Vector2d::Zero();
  bool pressed = false;
};

/// One knot of the script's pointer path: from time t [s] of the script clock on the pointer is `pointer`,
/// reached in a straight line from the knot before (glide, same mechanism) or by a jump at t.
struct ScriptKnot {
  double t = 0;
  ScriptPointer pointer;
  bool glide = false;
};

/// What a script acts on. Mechanisms are indexed as in ScriptStep (mechanisms::Index of the kind).
class ScriptTarget {
 public:
  virtual ~ScriptTarget() = default;
  /// A knot of the pointer's path, given up to the lookahead before its time (in time order).
  virtual void PointerKnot(const ScriptKnot& k) = 0;
  /// m's end-effector as the loop last reported it, in m's W [m].
  virtual Eigen::Vector2d EndEffector(int m) const = 0;
  /// A key press as the keyboard gives it (script.h: r t c l n h z).
  virtual void Key(char k) = 0;
  /// The view as a right-button drag of (dx, dy) pixels, and as wheel notches.
  virtual void RotateView(double dx_px, double dy_px) = 0;
  virtual void ZoomView(double steps) = 0;
  /// Selects m's case of that name; false when there is none (then no case is selected).
  virtual bool SelectCase(int m, const std::string& name) = 0;
  /// The mode m's panel shows, and a mode change of m (the mode check may refuse it).
  virtual mechanisms::Mode mode(int m) const = 0;
  virtual void SendMode(int m, const mechanisms::Mode& mode) = 0;
  /// A layer or view toggle by name; false when there is no such name.
  virtual bool SetLayer(const std::string& name, bool on) = 0;
  /// `panels open|friction|serial|fivebar|device|evaluation|view` (the tour: StartTour).
  virtual void ShowPanels(const std::string& what) = 0;
  virtual void StartTour() = 0;
  virtual bool TourActive() const = 0;
  virtual void LoadScene(const std::string& path) = 0;
  /// A parameter by its key (App::SetParameter); the error text when refused.
  virtual std::optional<std::string> SetParameter(const std::string& key, const std::string& value, int linkage) = 0;
};

class ScriptPlayer {
 public:
  /// Replays steps from the next Step on; the script clock's time of the first Step is the timeline's 0.
  void Load(std::vector<ScriptStep> steps);
  /// How far ahead of the clock the pointer's steps are played [s] (0: at their time).
  void SetLookahead(double seconds) { lookahead_s_ = seconds; }
  /// How far after the clock a step that follows a step run at the clock is put at the least [s] (the time
  /// the pointer's knots need to reach the devices).
  void SetMargin(double seconds) { margin_s_ = seconds; }
  /// True when no script is loaded, or every step has run and the clock has passed the timeline's end (the
  /// last wait, the pointer's last knot).
  bool Done() const { return pos_ >= steps_.size() && (!started_ || now_s_ >= std::max(last_knot_s_, due_s_)); }
  /// Runs every step due at script-clock time now_s [s] in frame frame_index (one call a frame).
  void Step(double now_s, int frame_index, ScriptTarget& target);
  /// The pointer at script-clock time t [s] (what the knots given so far say).
  ScriptPointer PointerAt(double t) const;
  /// The last step's error ("script line N: ..."), empty when none.
  const std::string& error() const { return error_; }

 private:
  void Knot(double t, const ScriptPointer& p, bool glide, ScriptTarget& target);

  std::vector<ScriptStep> steps_;
  std::size_t pos_ = 0;
  bool started_ = false;
  double due_s_ = 0;  // when the current step is due on the timeline
  double now_s_ = 0;  // the clock at the last Step
  double lookahead_s_ = 0;
  double margin_s_ = 0;
  int step_start_frame_ = -1;  // frames / tour: the frame they started in (-1: not started)
  ScriptPointer pointer_;      // the pointer after the last knot given
  double last_knot_s_ = -1e300;
  std::deque<ScriptKnot> knots_;  // the knots given, for PointerAt (those long passed are dropped)
  std::string error_;
};

}  // namespace kinhaptics::gui
