#pragma once
// Private to gui/src: the App's evaluation, shared by app.cpp, panels.cpp and compare_view.cpp (the
// per-mechanism state is the session's Side: session.h).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app.h"

namespace kinhaptics::gui {

namespace mech = kinhaptics::mechanisms;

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
