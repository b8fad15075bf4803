#pragma once
// Control interface of the stand-in HD library (tests only). The tests dlopen the same file as the device
// under test and look these up with dlsym, so both share one instance of the fake's state.

extern "C" {
typedef void (*PFN_fakehd_reset)(void);
typedef void (*PFN_fakehd_set_fail_init)(int fail);
typedef void (*PFN_fakehd_set_manual)(int manual);
typedef void (*PFN_fakehd_run_frames)(int n);
typedef void (*PFN_fakehd_set_hand)(double x_mm, double y_mm, double z_mm, double stiffness_n_per_m);
typedef void (*PFN_fakehd_set_buttons)(int buttons);
typedef void (*PFN_fakehd_inject_error)(unsigned code, long at_frame);
typedef void (*PFN_fakehd_drop)(long at_frame, int silent);
typedef long (*PFN_fakehd_frames)(void);
typedef long (*PFN_fakehd_force_count)(void);
typedef void (*PFN_fakehd_force)(long i, double out[3]);
typedef double (*PFN_fakehd_max_force_norm)(void);
typedef long (*PFN_fakehd_nonfinite_forces)(void);
typedef long (*PFN_fakehd_over_limit_forces)(void);
typedef long (*PFN_fakehd_protocol_errors)(void);
typedef int (*PFN_fakehd_call_index)(const char* name);
typedef int (*PFN_fakehd_call_count)(const char* name);
typedef int (*PFN_fakehd_last_priority)(void);
typedef void (*PFN_fakehd_position)(double out_mm[3]);
// An error class held over frames [from, to] (hdGetError reports it once per frame, as the device does while
// the condition lasts): force errors (HD_WARM_MOTORS, HD_EXCEEDED_MAX_VELOCITY, ...) or any other code.
typedef void (*PFN_fakehd_inject_errors)(unsigned code, long from_frame, long to_frame);
// The automatic scheduler thread stops calling back for ms milliseconds before frame at_frame, with no error.
typedef void (*PFN_fakehd_gap)(long at_frame, int ms);
// How many times the callback returned HD_CALLBACK_DONE (the fake then stops calling it, as the real
// scheduler does), and how many HDAPI calls other than the shutdown (hdStopScheduler, hdUnschedule,
// hdDisableDevice) came after the first HD_CALLBACK_DONE.
typedef int (*PFN_fakehd_done_returns)(void);
// The normalised motor temperature (HD_MOTOR_TEMPERATURE: 0 room, 1 overheat; HD_WARM_MOTORS at 1 and above).
typedef void (*PFN_fakehd_set_motor_temperature)(double t);
typedef double (*PFN_fakehd_motor_temperature)(void);
typedef int (*PFN_fakehd_calls_after_done)(void);
}
