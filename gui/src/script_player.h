#pragma once
// The player of GUI scripts (script.h): runs the parsed steps against wall time, one call a frame, through a
// narrow interface to what a script moves (the pointer, the view, the panels, the scene and its parameters).
// No ImGui here: the App is one target (app.cpp), a test's fake another (tests/gui/script_player_test.cpp).

#include <Eigen/Core>
#include <cstddef>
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

/// What a script acts on. Mechanisms are indexed as in ScriptStep (mechanisms::Index of the kind).
class ScriptTarget {
 public:
  virtual ~ScriptTarget() = default;
  virtual ScriptPointer pointer() const = 0;
  virtual void SetPointer(const ScriptPointer& p) = 0;
  /// The mechanism being dragged, -1 none.
  virtual void SetCaught(int m) = 0;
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
  /// Replays steps from the next Step on.
  void Load(std::vector<ScriptStep> steps);
  /// True when no script is loaded or it has run to its end.
  bool Done() const { return pos_ >= steps_.size(); }
  /// Runs every step due at wall time now_s [s] in frame frame_index (one call a frame): the instant steps
  /// at once, a move, wait, frames or tour until its end.
  void Step(double now_s, int frame_index, ScriptTarget& target);
  /// The last step's error ("script line N: ..."), empty when none.
  const std::string& error() const { return error_; }

 private:
  std::vector<ScriptStep> steps_;
  std::size_t pos_ = 0;
  double step_start_s_ = -1;
  int step_start_frame_ = 0;
  Eigen::Vector2d move_from_W_ = Eigen::Vector2d::Zero();
  std::string error_;
};

}  // namespace kinhaptics::gui
