// The player of GUI scripts: the steps of script.h on the script's timeline, through ScriptTarget.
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

// The pointer's steps and the waits between them: played ahead of the clock (the lookahead).
bool OnTimeline(ScriptVerb v) {
  return v == ScriptVerb::kHover || v == ScriptVerb::kMove || v == ScriptVerb::kRelease || v == ScriptVerb::kWait;
}

bool IsPointer(ScriptVerb v) {
  return v == ScriptVerb::kHover || v == ScriptVerb::kMove || v == ScriptVerb::kRelease || v == ScriptVerb::kCatch;
}

}  // namespace

void ScriptPlayer::Load(std::vector<ScriptStep> steps) {
  steps_ = std::move(steps);
  pos_ = 0;
  started_ = false;
  step_start_frame_ = -1;
}

void ScriptPlayer::Knot(double t, const ScriptPointer& p, bool glide, ScriptTarget& target) {
  const ScriptKnot k{t, p, glide && p.mechanism == pointer_.mechanism};
  pointer_ = p;
  last_knot_s_ = t;
  knots_.push_back(k);
  target.PointerKnot(k);
}

ScriptPointer ScriptPlayer::PointerAt(double t) const {
  ScriptPointer p;  // before the first knot: none
  for (std::size_t i = 0; i < knots_.size(); ++i) {
    const ScriptKnot& k = knots_[i];
    if (k.t > t) {
      if (k.glide && i > 0 && k.t > knots_[i - 1].t) {
        const double a = std::clamp((t - knots_[i - 1].t) / (k.t - knots_[i - 1].t), 0.0, 1.0);
        p.p_W = knots_[i - 1].pointer.p_W + a * (k.pointer.p_W - knots_[i - 1].pointer.p_W);
      }
      return p;
    }
    p = k.pointer;
  }
  return p;
}

void ScriptPlayer::Step(double now_s, int frame_index, ScriptTarget& target) {
  now_s_ = now_s;
  if (!started_ && pos_ < steps_.size()) {
    started_ = true;
    due_s_ = now_s;
  }
  // Knots two or more behind the clock are no longer needed for PointerAt.
  while (knots_.size() > 2 && knots_[1].t <= now_s) knots_.pop_front();
  while (pos_ < steps_.size()) {
    const ScriptStep& st = steps_[pos_];
    const bool timeline = OnTimeline(st.verb);
    if (due_s_ > now_s + (timeline ? lookahead_s_ : 0.0)) return;
    // A step run at the clock is late by up to a frame: what follows is timed from the clock. A knot of the
    // pointer is given at least a margin ahead of the clock (the time it needs to reach the device); a knot
    // that would be late (a frame later than the lookahead) moves what follows on instead.
    if (IsPointer(st.verb)) {
      due_s_ = std::max(due_s_, now_s + margin_s_);
    } else if (!timeline) {
      due_s_ = std::max(due_s_, now_s);
    }
    bool done = true;
    switch (st.verb) {
      case ScriptVerb::kHover:
        Knot(due_s_, {true, st.mechanism, st.p_W, false}, false, target);
        break;
      case ScriptVerb::kCatch:
        Knot(due_s_, {true, st.mechanism, target.EndEffector(st.mechanism), true}, false, target);
        break;
      case ScriptVerb::kMove: {
        ScriptPointer p = pointer_;
        p.valid = true;
        if (p.mechanism != st.mechanism || st.seconds <= 0) {
          // Onto the other mechanism: no glide across from the first one's W; a move of no time: a jump.
          p.mechanism = st.mechanism;
          p.p_W = st.p_W;
          Knot(due_s_ + st.seconds, p, false, target);
        } else {
          Knot(due_s_, p, false, target);  // held until the move starts
          p.p_W = st.p_W;
          Knot(due_s_ + st.seconds, p, true, target);
        }
        due_s_ += st.seconds;
        break;
      }
      case ScriptVerb::kRelease: {
        ScriptPointer p = pointer_;
        p.pressed = false;
        Knot(due_s_, p, false, target);
        break;
      }
      case ScriptVerb::kWait:
        due_s_ += st.seconds;
        break;
      case ScriptVerb::kFrames:
        if (step_start_frame_ < 0) step_start_frame_ = frame_index;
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
          // Without ASM: the assembly mode the working mode has where E is (0: the session resolves it).
          mode.assembly = st.ints.size() > 2 ? st.ints[2] : 0;
        }
        target.SendMode(st.mechanism, mode);
        break;
      }
      case ScriptVerb::kLayer:
        if (!target.SetLayer(st.text, st.value == "on")) error_ = LineError(st, "no layer", st.text);
        break;
      case ScriptVerb::kPanels:
        if (st.text == "tour") {
          if (step_start_frame_ < 0) {
            step_start_frame_ = frame_index;
            target.StartTour();
          }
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
    step_start_frame_ = -1;
  }
}

}  // namespace kinhaptics::gui
