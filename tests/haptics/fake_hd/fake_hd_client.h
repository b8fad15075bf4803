#pragma once
// Test helper: opens the stand-in HD library (the same file the device dlopens) and resolves its control
// functions, so that a test drives the fake and inspects what it was sent.

#include <dlfcn.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "fake_hd_control.h"

struct FakeHdClient {
  void* lib = nullptr;
  PFN_fakehd_reset reset = nullptr;
  PFN_fakehd_set_fail_init set_fail_init = nullptr;
  PFN_fakehd_set_manual set_manual = nullptr;
  PFN_fakehd_run_frames run_frames = nullptr;
  PFN_fakehd_set_hand set_hand = nullptr;
  PFN_fakehd_set_buttons set_buttons = nullptr;
  PFN_fakehd_inject_error inject_error = nullptr;
  PFN_fakehd_drop drop = nullptr;
  PFN_fakehd_frames frames = nullptr;
  PFN_fakehd_force_count force_count = nullptr;
  PFN_fakehd_force force = nullptr;
  PFN_fakehd_max_force_norm max_force_norm = nullptr;
  PFN_fakehd_nonfinite_forces nonfinite_forces = nullptr;
  PFN_fakehd_over_limit_forces over_limit_forces = nullptr;
  PFN_fakehd_protocol_errors protocol_errors = nullptr;
  PFN_fakehd_call_index call_index = nullptr;
  PFN_fakehd_call_count call_count = nullptr;
  PFN_fakehd_last_priority last_priority = nullptr;
  PFN_fakehd_position position = nullptr;
  PFN_fakehd_inject_errors inject_errors = nullptr;
  PFN_fakehd_gap gap = nullptr;
  PFN_fakehd_done_returns done_returns = nullptr;
  PFN_fakehd_calls_after_done calls_after_done = nullptr;
  PFN_fakehd_set_motor_temperature set_motor_temperature = nullptr;
  PFN_fakehd_motor_temperature motor_temperature = nullptr;

  static const char* Path() { return KINHAPTICS_FAKE_HD_PATH; }

  FakeHdClient() {
    lib = dlopen(Path(), RTLD_NOW | RTLD_LOCAL);
    if (lib == nullptr) throw std::runtime_error(std::string("cannot dlopen the fake HD library: ") + dlerror());
    Get("fakehd_reset", &reset);
    Get("fakehd_set_fail_init", &set_fail_init);
    Get("fakehd_set_manual", &set_manual);
    Get("fakehd_run_frames", &run_frames);
    Get("fakehd_set_hand", &set_hand);
    Get("fakehd_set_buttons", &set_buttons);
    Get("fakehd_inject_error", &inject_error);
    Get("fakehd_drop", &drop);
    Get("fakehd_frames", &frames);
    Get("fakehd_force_count", &force_count);
    Get("fakehd_force", &force);
    Get("fakehd_max_force_norm", &max_force_norm);
    Get("fakehd_nonfinite_forces", &nonfinite_forces);
    Get("fakehd_over_limit_forces", &over_limit_forces);
    Get("fakehd_protocol_errors", &protocol_errors);
    Get("fakehd_call_index", &call_index);
    Get("fakehd_call_count", &call_count);
    Get("fakehd_last_priority", &last_priority);
    Get("fakehd_position", &position);
    Get("fakehd_inject_errors", &inject_errors);
    Get("fakehd_gap", &gap);
    Get("fakehd_done_returns", &done_returns);
    Get("fakehd_calls_after_done", &calls_after_done);
    Get("fakehd_set_motor_temperature", &set_motor_temperature);
    Get("fakehd_motor_temperature", &motor_temperature);
    reset();
  }
  ~FakeHdClient() {
    reset();
    dlclose(lib);
  }
  FakeHdClient(const FakeHdClient&) = delete;
  FakeHdClient& operator=(const FakeHdClient&) = delete;

 private:
  template <typename Fn>
  void Get(const char* name, Fn* fn) {
    void* sym = dlsym(lib, name);
    if (sym == nullptr) throw std::runtime_error(std::string("fake HD library lacks ") + name);
    *fn = reinterpret_cast<Fn>(sym);
  }
};
