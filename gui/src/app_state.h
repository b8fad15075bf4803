#pragma once
// Private to gui/src: the App's per-mechanism state and the evaluation, shared by app.cpp and panels.cpp.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/workspace_map.h"

namespace kinhaptics::gui {

namespace mech = kinhaptics::mechanisms;

struct App::Side {
  int index = kSerial;
  engine::SimulationParams params;  // the last good parameters, in force in the loop
  engine::Mode mode;                // the mode the panel shows: the live one, or one just sent (mode_pending)
  bool mode_pending = false;        // a mode or reset sent; the loop's answer is not in the snapshot yet
  std::uint64_t mode_sent_tick = 0; // the snapshot's tick when it was sent
  std::optional<Eigen::Vector2d> reset_p_W;  // where a pending reset puts E [m]
  std::string mode_refusal;         // why the last mode change was refused (shown until the next change)
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  // W's origin in the world [m]
  std::unique_ptr<haptics::MouseDevice> mouse;
  std::unique_ptr<haptics::ServoLoop> loop;
  haptics::Snapshot snap;
  bool have_snap = false;
  MapLayers maps;
  std::vector<TrajectoryPoint> trajectory;
  std::uint32_t seen_notices = 0;
  std::string notice;               // the loop's latest notice text, shown in the panels
  // Panel edits (GUI-edge values; degrees carry _deg).
  std::string input_error;          // the last invalid input, shown where it was typed
  std::string input_error_field;
  std::array<float, 2> dk_deg{0, 0};
  bool dk_follow = true;            // the sliders follow the live configuration until touched
  std::array<float, 2> ik_point{0.2f, 0.1f};
  int ik_pick = -1;
  haptics::DeviceKind want_device = haptics::DeviceKind::kMouse;
  bool device_pending = false;      // want_device not yet sent (waiting for the other loop to let go)
  bool params_pending = false;      // params changed in the GUI, not yet sent to the loop
  double params_sent_s = -1e9;      // wall time of the last kSetParams [s]
  double params_changed_s = -1e9;   // wall time of the last change [s]
  bool compare = false;             // the compare ghost asked for (snap.compare: it runs)

  bool IsSerial() const { return index == kSerial; }
  int ModeIndex() const {
    return IsSerial() ? mech::SerialModeIndex(mode.posture) : mech::WorkingModeIndex(mode.working);
  }
};

struct App::Evaluation {
  bool running = false;
  Trial current;                            // what and how; its metrics copied from recorder after each frame
  scenes::TrialRecorder recorder;           // the current trial's metrics, from the catch
  std::vector<Trial> trials;
  int last_caught = -1;
  std::string abandoned;                    // why the last trial ended early, shown in the panel
  int abandoned_count = 0;                  // trials ended early by a case change or a scene load
  // The compare ghost's trial, run alongside the current one (compare_view.cpp).
  bool ghost_running = false;
  Trial ghost;
  scenes::TrialRecorder ghost_recorder;     // the ghost's motion (its E, its definer, the force it would send)
  double ghost_reached_s = -1;              // the ghost's time to the target, or -1 [s]
};

}  // namespace kinhaptics::gui
