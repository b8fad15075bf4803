// The script player: the steps of script.h run against wall time, through ScriptTarget.
#include "script_player.h"

#include <algorithm>

namespace kinhaptics::gui {

namespace {

// "script line N: WHAT" or, with a name, "script line N: WHAT 'NAME'".
std::string LineError(const ScriptStep& st, const char* what, const std::string& name = {}) {
  std::string e = "script line ";
  e += std::to_string(st.line);
  e += ": ";
  e += what;
  if (!name.empty()) {
    e += " '";
    e += name;
    e += "'";
  }
  return e;
}

}  // namespace

void ScriptPlayer::Load(std::vector<ScriptStep> steps) {
  steps_ = std::move(steps);
  pos_ = 0;
  step_start_s_ = -1;
}

void ScriptPlayer::Step(double now_s, int frame_index, ScriptTarget& target) {
  while (pos_ < steps_.size()) {
    const ScriptStep& st = steps_[pos_];
    if (step_start_s_ < 0) {
      step_start_s_ = now_s;
      step_start_frame_ = frame_index;
      move_from_W_ = target.pointer().p_W;
    }
    const double elapsed = now_s - step_start_s_;
    bool done = true;
    switch (st.verb) {
      case ScriptVerb::kHover:
        target.SetPointer({true, st.mechanism, st.p_W, false});
        target.SetCaught(-1);
        break;
      case ScriptVerb::kCatch:
        target.SetPointer({true, st.mechanism, target.EndEffector(st.mechanism), true});
        target.SetCaught(st.mechanism);
        break;
      case ScriptVerb::kMove: {
        ScriptPointer p = target.pointer();
        if (p.mechanism != st.mechanism) {
          p.mechanism = st.mechanism;
          move_from_W_ = st.p_W;
        }
        const double a = st.seconds > 0 ? std::clamp(elapsed / st.seconds, 0.0, 1.0) : 1.0;
        p.valid = true;
        p.p_W = move_from_W_ + a * (st.p_W - move_from_W_);
        target.SetPointer(p);
        done = a >= 1.0;
        break;
      }
      case ScriptVerb::kRelease: {
        ScriptPointer p = target.pointer();
        p.pressed = false;
        target.SetPointer(p);
        target.SetCaught(-1);
        break;
      }
      case ScriptVerb::kWait:
        done = elapsed >= st.seconds;
        break;
      case ScriptVerb::kFrames:
        done = frame_index - step_start_frame_ >= st.frames;
        break;
      case ScriptVerb::kKey:
        target.Key(st.text[0]);
        break;
      case ScriptVerb::kRotate:
        target.RotateView(st.p_W.x(), st.p_W.y());
        break;
      case ScriptVerb::kZoom:
        target.ZoomView(st.zoom_steps);
        break;
      case ScriptVerb::kCase:
        if (!target.SelectCase(st.mechanism, st.text)) error_ = LineError(st, "no case", st.text);
        break;
      case ScriptVerb::kMode: {
        mechanisms::Mode mode = target.mode(st.mechanism);
        if (st.mechanism == mechanisms::Index(mechanisms::MechanismKind::kSerial)) {
          mode.posture = st.ints[0];
        } else {
          mode.working = {st.ints[0], st.ints[1]};
          if (st.ints.size() > 2) mode.assembly = st.ints[2];
        }
        target.SendMode(st.mechanism, mode);
        break;
      }
      case ScriptVerb::kLayer:
        if (!target.SetLayer(st.text, st.value == "on")) error_ = LineError(st, "no layer", st.text);
        break;
      case ScriptVerb::kPanels:
        if (st.text == "tour") {
          if (step_start_frame_ == frame_index) target.StartTour();
          done = !target.TourActive();
        } else {
          target.ShowPanels(st.text);
        }
        break;
      case ScriptVerb::kLoad:
        target.LoadScene(st.text);
        break;
      case ScriptVerb::kSet:
        if (auto err = target.SetParameter(st.text, st.value, st.mechanism)) error_ = LineError(st, err->c_str());
        break;
    }
    if (!done) return;
    ++pos_;
    step_start_s_ = -1;
  }
}

}  // namespace kinhaptics::gui
