# Tests of gui/. Unit tests of the frame builder's parts (no window), and the screenshot tests: ctest runs the
# real `kinhaptics gui ... --screenshot` under xvfb-run (Mesa's software OpenGL), then a checker reads the PNG
# and its status JSON. These are the only tests of the project that open a window.
add_executable(gui_tests
  camera_test.cpp
  script_test.cpp
  script_player_test.cpp
  mesh_test.cpp
  app_params_test.cpp
  session_test.cpp
  legend_test.cpp
  mode_check_test.cpp
  label_layout_test.cpp
)
target_include_directories(gui_tests PRIVATE ${PROJECT_SOURCE_DIR}/gui/src)
target_link_libraries(gui_tests PRIVATE kinhaptics::gui_core kinhaptics::options GTest::gtest_main)
gtest_discover_tests(gui_tests DISCOVERY_MODE PRE_TEST)

find_program(XVFB_RUN xvfb-run)
if(NOT XVFB_RUN)
  message(STATUS "xvfb-run not found: the GUI screenshot tests are not registered")
  return()
endif()

add_executable(gui_screenshot_check screenshot_test.cpp device_screenshot_test.cpp)
target_link_libraries(gui_screenshot_check PRIVATE kinhaptics::options GTest::gtest_main PkgConfig::STB
  nlohmann_json::nlohmann_json)

set(shots ${CMAKE_CURRENT_BINARY_DIR}/shots)
file(MAKE_DIRECTORY ${shots})
set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(BROKEN_SCENE ${data}/broken.toml)
configure_file(${data}/broken_load.script ${CMAKE_CURRENT_BINARY_DIR}/broken_load.script @ONLY)
set(FOREIGN_CSV ${data}/foreign.csv)
configure_file(${data}/evaluation.script ${CMAKE_CURRENT_BINARY_DIR}/evaluation.script @ONLY)
set(SERIAL_ONLY_SCENE ${data}/serial_only.toml)
configure_file(${data}/serial_only_load.script ${CMAKE_CURRENT_BINARY_DIR}/serial_only_load.script @ONLY)
set(xvfb ${XVFB_RUN} -a -s "-screen 0 1600x900x24")

# The ASan build: LeakSanitizer stays quiet about Mesa's driver (unloaded before the leak check, it used to
# fail every screenshot test with 112 bytes in "<unknown module>") and still reports a leak of ours.
if(KINHAPTICS_SANITIZE)
  pkg_check_modules(GLFW_LEAK REQUIRED IMPORTED_TARGET glfw3)
  find_package(OpenGL REQUIRED COMPONENTS OpenGL)
  add_executable(gui_leak_check leak_check_test.cpp ${PROJECT_SOURCE_DIR}/gui/src/leak_check.cpp)
  target_include_directories(gui_leak_check PRIVATE ${PROJECT_SOURCE_DIR}/gui/src)
  target_link_libraries(gui_leak_check PRIVATE kinhaptics::options PkgConfig::GLFW_LEAK OpenGL::GL ${CMAKE_DL_LIBS})
  add_test(NAME gui_lsan_mesa_quiet COMMAND ${xvfb} $<TARGET_FILE:gui_leak_check>)
  set_tests_properties(gui_lsan_mesa_quiet PROPERTIES RESOURCE_LOCK xvfb TIMEOUT 60
    FAIL_REGULAR_EXPRESSION "LeakSanitizer")
  add_test(NAME gui_lsan_reports_our_leak COMMAND ${xvfb} $<TARGET_FILE:gui_leak_check> leak)
  set_tests_properties(gui_lsan_reports_our_leak PROPERTIES RESOURCE_LOCK xvfb TIMEOUT 60
    PASS_REGULAR_EXPRESSION "ERROR: LeakSanitizer: detected memory leaks.*Direct leak of 112 byte.*leak_check_test.cpp")
endif()

# name; arguments after `kinhaptics gui`. Each run writes shots/NAME.png and shots/NAME.png.json.
function(kinhaptics_gui_shot name)
  add_test(NAME gui_shot_${name}
    COMMAND ${xvfb} $<TARGET_FILE:kinhaptics> gui ${ARGN} --screenshot ${shots}/${name}.png)
  # One X server at a time (xvfb-run -a can race for a display number); software GL is slow: 60 s cap.
  set_tests_properties(gui_shot_${name} PROPERTIES FIXTURES_SETUP gui_shot_${name} RESOURCE_LOCK xvfb TIMEOUT 60)
  # Trials a shot records without --results go to the per-user data folder: the build's, not the user's.
  set_tests_properties(gui_shot_${name} PROPERTIES
    ENVIRONMENT_MODIFICATION "XDG_DATA_HOME=set:${CMAKE_CURRENT_BINARY_DIR}/data_home")
endfunction()

kinhaptics_gui_shot(default --frames 4)
kinhaptics_gui_shot(singular --frames 3 --script ${data}/singular.script)
kinhaptics_gui_shot(safe --frames 3 --script ${data}/safe.script)
kinhaptics_gui_shot(broken_arg ${data}/broken.toml --frames 3)
kinhaptics_gui_shot(broken_load --frames 3 --script ${CMAKE_CURRENT_BINARY_DIR}/broken_load.script)
# A script with a BOM and CRLF loads a dynamically unstable scene (`load unstable.toml`, relative to data/).
kinhaptics_gui_shot(unstable_load --frames 3 --script ${data}/unstable_load.script)
set_tests_properties(gui_shot_unstable_load PROPERTIES WORKING_DIRECTORY ${data})

# Paths that are no script or no screenshot: one line naming the path and exit 2, before any window opens.
# CMake drops empty arguments: <empty> stands for '' and the shell puts it back.
function(kinhaptics_gui_refused name expected)
  add_test(NAME gui_refuses_${name} COMMAND sh -c [[
exp="$1"; shift; n=$#; i=0
while [ $i -lt $n ]; do a="$1"; shift; [ "$a" = "<empty>" ] && a=""; set -- "$@" "$a"; i=$((i+1)); done
out=$("$@" 2>&1); rc=$?; echo "$out"
[ $rc -eq 2 ] && [ "$(echo "$out" | wc -l)" -eq 1 ] && case "$out" in *"$exp"*) ;; *) exit 1;; esac]]
    sh "${expected}" $<TARGET_FILE:kinhaptics> gui ${ARGN})
endfunction()
kinhaptics_gui_refused(script_folder "${data}: is a folder, not a script file" --script ${data} --screenshot ${shots}/never.png)
kinhaptics_gui_refused(script_empty "--script: expected a file path, got ''" --script <empty> --screenshot ${shots}/never.png)
kinhaptics_gui_refused(script_device "is a character device, not a script file" --script /dev/zero --screenshot ${shots}/never.png)
kinhaptics_gui_refused(screenshot_empty "--screenshot: expected a file path, got ''" --screenshot <empty>)
kinhaptics_gui_refused(size_too_large "--size: expected WxH with 64 <= W <= 3840 and 64 <= H <= 2160, got '8192x8192'"
  --size 8192x8192 --screenshot ${shots}/never.png)
# The evaluation run appends to a results file of its own, emptied first so that the checker sees one run.
set(EVALUATION_RESULTS ${shots}/evaluation_results.csv)
add_test(NAME gui_evaluation_results_clean COMMAND ${CMAKE_COMMAND} -E rm -f ${EVALUATION_RESULTS})
set_tests_properties(gui_evaluation_results_clean PROPERTIES FIXTURES_SETUP gui_evaluation_results_clean)
kinhaptics_gui_shot(evaluation --frames 2 --results ${EVALUATION_RESULTS} --participant from-cli
  --script ${CMAKE_CURRENT_BINARY_DIR}/evaluation.script)
set_tests_properties(gui_shot_evaluation PROPERTIES FIXTURES_REQUIRED gui_evaluation_results_clean)
# The compare ghost during the five-bar lesson's flick, both trials recorded to a results file of its own.
set(COMPARE_RESULTS ${shots}/compare_results.csv)
add_test(NAME gui_compare_results_clean COMMAND ${CMAKE_COMMAND} -E rm -f ${COMPARE_RESULTS})
set_tests_properties(gui_compare_results_clean PROPERTIES FIXTURES_SETUP gui_compare_results_clean)
kinhaptics_gui_shot(compare ${PROJECT_SOURCE_DIR}/scenes/lesson_fivebar_dynamic.toml --frames 2
  --results ${COMPARE_RESULTS} --participant compare-test --script ${data}/compare.script)
set_tests_properties(gui_shot_compare PROPERTIES FIXTURES_REQUIRED gui_compare_results_clean)
# The layout and the legends at 1600 x 900 and 1280 x 720;
kinhaptics_gui_shot(default_720 --frames 4 --size 1280x720)
foreach(size 1600x900 1280x720)
  kinhaptics_gui_shot(tour_${size} --frames 2 --size ${size} --script ${data}/tour.script)
  kinhaptics_gui_shot(layers_${size} --frames 2 --size ${size} --script ${data}/layers.script)
endforeach()
# the origin and target labels of the close cases (item 4);
foreach(m serial fivebar)
  kinhaptics_gui_shot(close_${m} --frames 2 --script ${data}/close_${m}.script)
endforeach()
# a serial-only lesson leaves the five-bar as it was (item 8);
kinhaptics_gui_shot(serial_only --frames 2 --script ${CMAKE_CURRENT_BINARY_DIR}/serial_only_load.script)
# undo and the help overlay (item 11);
kinhaptics_gui_shot(undo_before --frames 2 --script ${data}/undo_before.script)
kinhaptics_gui_shot(help_undo --frames 2 --script ${data}/help_undo.script)
# the start view and the reset view (item 7);
foreach(v start rotated reset)
  kinhaptics_gui_shot(view_${v} --frames 2 --script ${data}/view_${v}.script)
endforeach()
# a refused assembly change (item 1); a trial cut short by a case change (item 10).
kinhaptics_gui_shot(refused_mode --frames 3 --script ${data}/refused_mode.script)
kinhaptics_gui_shot(refused_mode_720 --frames 3 --size 1280x720 --script ${data}/refused_mode.script)
set(ABANDONED_RESULTS ${shots}/abandoned_results.csv)
add_test(NAME gui_abandoned_results_clean COMMAND ${CMAKE_COMMAND} -E rm -f ${ABANDONED_RESULTS})
set_tests_properties(gui_abandoned_results_clean PROPERTIES FIXTURES_SETUP gui_abandoned_results_clean)
kinhaptics_gui_shot(abandoned --frames 3 --results ${ABANDONED_RESULTS} --script ${data}/abandoned.script)
set_tests_properties(gui_shot_abandoned PROPERTIES FIXTURES_REQUIRED gui_abandoned_results_clean)

# The stylus, through the stand-in HD library of tests/haptics: found at start, it drives the serial arm on a
# workspace fitted to the arm's map box (scale 6.125, offset (0, -0.06125) m for the default scene: a device
# point D [mm] is W = offset + 6.125 D / 1000), and a scripted hand catches the "smooth" case's origin
# (0.25, 0) m = (40.816, 10.0) mm and drags it to the target (0.10, 0.22) m = (16.327, 45.918) mm, then on out
# of the workspace to (0.2, 0.4) m = (32.653, 75.306) mm and holds it there: the stretched arm stops E and the
# coupler pulls the hand back, with a force the safety layer keeps within the device's. A change of the
# default scene's serial geometry moves these points; the checker then says that the target was missed.
# The hand rests a second pressed on the origin and on the target (the evaluation reads every servo tick; the
# rest is for the screenshot, taken at the GUI's frame rate, a few Hz under Xvfb on a busy machine).
if(TARGET fake_hd)
  set(STYLUS_RESULTS ${shots}/stylus_results.csv)
  add_test(NAME gui_stylus_results_clean COMMAND ${CMAKE_COMMAND} -E rm -f ${STYLUS_RESULTS})
  set_tests_properties(gui_stylus_results_clean PROPERTIES FIXTURES_SETUP gui_stylus_results_clean)
  kinhaptics_gui_shot(stylus --frames 2 --results ${STYLUS_RESULTS} --participant stylus-test
    --script ${data}/stylus.script)
  set_tests_properties(gui_shot_stylus PROPERTIES FIXTURES_REQUIRED gui_stylus_results_clean
    ENVIRONMENT "KINHAPTICS_HD_LIBRARY=$<TARGET_FILE:fake_hd>;FAKEHD_HAND_PATH=0 0 0 0 0, 3.0 40.816 10.0 0 0, 4.0 40.816 10.0 0 1, 5.0 40.816 10.0 0 1, 6.5 16.327 45.918 0 1, 7.5 16.327 45.918 0 1, 8.3 32.653 75.306 0 1")
  # The same hand, and the device drops at frame 5500 (5.5 s), while E is held halfway to the target.
  kinhaptics_gui_shot(stylus_drop --frames 2 --results ${shots}/stylus_drop_results.csv
    --script ${data}/stylus_drop.script)
  set_tests_properties(gui_shot_stylus_drop PROPERTIES
    ENVIRONMENT "KINHAPTICS_HD_LIBRARY=$<TARGET_FILE:fake_hd>;FAKEHD_DROP_AT=5500;FAKEHD_HAND_PATH=0 0 0 0 0, 3.0 40.816 10.0 0 0, 4.0 40.816 10.0 0 1, 5.0 40.816 10.0 0 1, 6.5 16.327 45.918 0 1")
  # The same drop, then `set device.stylus reconnect` (the Device panel's button).
  kinhaptics_gui_shot(stylus_reconnect --frames 2 --results ${shots}/stylus_reconnect_results.csv
    --script ${data}/stylus_reconnect.script)
  set_tests_properties(gui_shot_stylus_reconnect PROPERTIES
    ENVIRONMENT "KINHAPTICS_HD_LIBRARY=$<TARGET_FILE:fake_hd>;FAKEHD_DROP_AT=5500;FAKEHD_HAND_PATH=0 0 0 0 0, 3.0 40.816 10.0 0 0, 4.0 40.816 10.0 0 1, 5.0 40.816 10.0 0 1, 6.5 16.327 45.918 0 1")
  # The stylus moved to the five-bar (`set device.stylus fivebar`, the Device panel's radio button).
  kinhaptics_gui_shot(stylus_fivebar --frames 2 --results ${shots}/stylus_fivebar_results.csv
    --script ${data}/stylus_fivebar.script)
  set_tests_properties(gui_shot_stylus_fivebar PROPERTIES ENVIRONMENT "KINHAPTICS_HD_LIBRARY=$<TARGET_FILE:fake_hd>")
  # A scene whose c (1.5 N) needs fitting into the stylus' envelope, its Friction panel's line (which
  # c is rendered and why) and its Device panel, at both sizes.
  foreach(size 1600x900 1280x720)
    foreach(panel friction device)
      kinhaptics_gui_shot(fitted_${panel}_${size} ${data}/fitted.toml --frames 2 --size ${size}
        --script ${data}/fitted_${panel}.script)
      set_tests_properties(gui_shot_fitted_${panel}_${size} PROPERTIES
        ENVIRONMENT "KINHAPTICS_HD_LIBRARY=$<TARGET_FILE:fake_hd>")
    endforeach()
  endforeach()
  # A force error (HD_WARM_MOTORS, 0x200) held from frame 500 on: the forces pause and stay paused when the
  # shot is taken; and one held over frames 500-1500 only: they resumed by then.
  kinhaptics_gui_shot(force_paused --frames 2 --script ${data}/force_pause.script)
  set_tests_properties(gui_shot_force_paused PROPERTIES
    ENVIRONMENT "KINHAPTICS_HD_LIBRARY=$<TARGET_FILE:fake_hd>;FAKEHD_ERRORS=0x200 500 100000000")
  kinhaptics_gui_shot(force_resumed --frames 2 --script ${data}/force_pause.script)
  set_tests_properties(gui_shot_force_resumed PROPERTIES
    ENVIRONMENT "KINHAPTICS_HD_LIBRARY=$<TARGET_FILE:fake_hd>;FAKEHD_ERRORS=0x200 500 1500")
endif()

# Checker suites; each needs the screenshots it reads.
function(kinhaptics_gui_check suite)
  add_test(NAME gui_check_${suite} COMMAND gui_screenshot_check --gtest_filter=${suite}.*)
  set_tests_properties(gui_check_${suite} PROPERTIES ENVIRONMENT KINHAPTICS_GUI_SHOTS=${shots}
    FIXTURES_REQUIRED "${ARGN}")
endfunction()
# The smallest accepted step (simulation.dt = 1e-5 s): the GUI keeps drawing (12 frames within the 60 s cap;
# the servo loops wake at 1 kHz and cut what they cannot run) and says when a loop is behind real time.
kinhaptics_gui_shot(dt_1e-5 ${data}/dt_1e-5.toml --frames 12)
add_executable(gui_realtime_check realtime_shot_test.cpp)
target_link_libraries(gui_realtime_check PRIVATE kinhaptics::options GTest::gtest_main nlohmann_json::nlohmann_json)
add_test(NAME gui_check_RealTime COMMAND gui_realtime_check)
set_tests_properties(gui_check_RealTime PROPERTIES ENVIRONMENT KINHAPTICS_GUI_SHOTS=${shots}
  FIXTURES_REQUIRED gui_shot_dt_1e-5)

kinhaptics_gui_check(DefaultScreenshot gui_shot_default)
kinhaptics_gui_check(SingularDrag gui_shot_singular)
kinhaptics_gui_check(SafeDrag gui_shot_safe)
kinhaptics_gui_check(CursorCue "gui_shot_singular;gui_shot_safe")
kinhaptics_gui_check(BrokenScene "gui_shot_broken_arg;gui_shot_broken_load;gui_shot_unstable_load")
kinhaptics_gui_check(Evaluation gui_shot_evaluation)
kinhaptics_gui_check(CompareGhost gui_shot_compare)
kinhaptics_gui_check(ModeRefusal "gui_shot_refused_mode;gui_shot_refused_mode_720")
kinhaptics_gui_check(SceneKeeps gui_shot_serial_only)
kinhaptics_gui_check(HelpAndUndo "gui_shot_undo_before;gui_shot_help_undo")
kinhaptics_gui_check(CaseLabels "gui_shot_close_serial;gui_shot_close_fivebar")
kinhaptics_gui_check(Legend "gui_shot_default;gui_shot_default_720;gui_shot_layers_1600x900;gui_shot_layers_1280x720")
kinhaptics_gui_check(Layout "gui_shot_tour_1600x900;gui_shot_tour_1280x720")
kinhaptics_gui_check(ResetView "gui_shot_view_start;gui_shot_view_rotated;gui_shot_view_reset")
kinhaptics_gui_check(AbandonedTrial gui_shot_abandoned)
if(TARGET fake_hd)
  kinhaptics_gui_check(Stylus gui_shot_stylus)
  kinhaptics_gui_check(StylusDrop gui_shot_stylus_drop)
  kinhaptics_gui_check(StylusReconnect gui_shot_stylus_reconnect)
  kinhaptics_gui_check(StylusOnTheFiveBar gui_shot_stylus_fivebar)
  kinhaptics_gui_check(FittedFriction "gui_shot_fitted_friction_1600x900;gui_shot_fitted_friction_1280x720;gui_shot_fitted_device_1600x900;gui_shot_fitted_device_1280x720")
  kinhaptics_gui_check(ForcePause "gui_shot_force_paused;gui_shot_force_resumed")
endif()

# Without a display, `kinhaptics` (no arguments) says so in one line and runs the default case headless.
add_test(NAME gui_no_display_runs_headless COMMAND env -u DISPLAY -u WAYLAND_DISPLAY $<TARGET_FILE:kinhaptics>)
set_tests_properties(gui_no_display_runs_headless PROPERTIES
  PASS_REGULAR_EXPRESSION "no display \\(DISPLAY is not set\\); running the default study case headless instead\n\\{.*\"reached\":true")

# The Haply 2DIY through the stand-in board (tests/haptics/fake_haply): gui_haply_shot owns the board's pty,
# runs the GUI on it (@PORT@) and writes the board's trace; the checker reads the trace, the PNG and its JSON.
if(TARGET fake_haply)
  add_executable(gui_haply_shot haply_shot.cpp)
  target_link_libraries(gui_haply_shot PRIVATE fake_haply kinhaptics::haptics kinhaptics::mechanisms kinhaptics::options
    nlohmann_json::nlohmann_json)
  add_test(NAME gui_shot_haply
    COMMAND gui_haply_shot ${shots}/haply_trace.json -- ${xvfb} $<TARGET_FILE:kinhaptics> gui --haply @PORT@
      --frames 2 --results ${shots}/haply_results.csv --script ${data}/haply.script --screenshot ${shots}/haply.png)
  # A stall time-out for a machine shared with parallel builds (the default 0.2 s tripped there).
  set_tests_properties(gui_shot_haply PROPERTIES FIXTURES_SETUP gui_shot_haply RESOURCE_LOCK xvfb TIMEOUT 90
    ENVIRONMENT "KINHAPTICS_HAPLY_STALL_TIMEOUT=2")
  # The same drag, and the board stalls at 6 s (from its set-up), mid-drag.
  add_test(NAME gui_shot_haply_stall
    COMMAND gui_haply_shot ${shots}/haply_stall_trace.json -- ${xvfb} $<TARGET_FILE:kinhaptics> gui --haply @PORT@
      --frames 2 --results ${shots}/haply_stall_results.csv --script ${data}/haply_stall.script
      --screenshot ${shots}/haply_stall.png)
  set_tests_properties(gui_shot_haply_stall PROPERTIES FIXTURES_SETUP gui_shot_haply_stall RESOURCE_LOCK xvfb
    TIMEOUT 90 ENVIRONMENT "KINHAPTICS_HAPLY_STALL_TIMEOUT=2;HAPLY_SHOT_FAULT=stall;HAPLY_SHOT_FAULT_AT=6")
  # The same drag, and SIGTERM to the GUI at 6 s (from the board's first packet), mid-drag.
  add_test(NAME gui_shot_haply_sigterm
    COMMAND gui_haply_shot ${shots}/haply_sigterm_trace.json -- ${xvfb} $<TARGET_FILE:kinhaptics> gui --haply @PORT@
      --frames 2 --results ${shots}/haply_sigterm_results.csv --script ${data}/haply_stall.script
      --screenshot ${shots}/haply_sigterm.png)
  set_tests_properties(gui_shot_haply_sigterm PROPERTIES FIXTURES_SETUP gui_shot_haply_sigterm RESOURCE_LOCK xvfb
    TIMEOUT 90 ENVIRONMENT "KINHAPTICS_HAPLY_STALL_TIMEOUT=2;HAPLY_SHOT_SIGNAL=TERM;HAPLY_SHOT_SIGNAL_AT=6")
  add_executable(gui_haply_check haply_screenshot_test.cpp)
  target_link_libraries(gui_haply_check PRIVATE kinhaptics::mechanisms kinhaptics::options GTest::gtest_main
    PkgConfig::STB nlohmann_json::nlohmann_json)
  foreach(suite_shot HaplyDrag:gui_shot_haply HaplyStall:gui_shot_haply_stall HaplySigterm:gui_shot_haply_sigterm)
    string(REPLACE ":" ";" pair ${suite_shot})
    list(GET pair 0 suite)
    list(GET pair 1 shot)
    add_test(NAME gui_check_${suite} COMMAND gui_haply_check --gtest_filter=${suite}.*)
    set_tests_properties(gui_check_${suite} PROPERTIES ENVIRONMENT KINHAPTICS_GUI_SHOTS=${shots}
      FIXTURES_REQUIRED ${shot})
  endforeach()
endif()

# The GUI a class relies on: trials that do not depend on the frame rate, every mode reachable from the panel,
# nothing hidden or overlapping (gui_class_check reads these shots; class_screenshot_test.cpp).
add_executable(gui_class_check class_screenshot_test.cpp)
target_link_libraries(gui_class_check PRIVATE kinhaptics::options GTest::gtest_main PkgConfig::STB
  nlohmann_json::nlohmann_json)
function(kinhaptics_class_check suite)
  add_test(NAME gui_check_${suite} COMMAND gui_class_check --gtest_filter=${suite}.*)
  set_tests_properties(gui_check_${suite} PROPERTIES ENVIRONMENT KINHAPTICS_GUI_SHOTS=${shots}
    FIXTURES_REQUIRED "${ARGN}")
endfunction()
# One trial script with the graphics capped at 8 Hz (1280 x 720) and at 60 Hz (640 x 360, so that a loaded
# machine's software GL gets as near it as it can): the same trials, reached or not, within 1 ms.
foreach(hz 8 60)
  set(size 1280x720)
  if(hz EQUAL 60)
    set(size 640x360)
  endif()
  add_test(NAME gui_frame_rate_${hz}_clean COMMAND ${CMAKE_COMMAND} -E rm -f ${shots}/frame_rate_${hz}.csv)
  set_tests_properties(gui_frame_rate_${hz}_clean PROPERTIES FIXTURES_SETUP gui_frame_rate_${hz}_clean)
  kinhaptics_gui_shot(frame_rate_${hz} --frames 2 --size ${size} --results ${shots}/frame_rate_${hz}.csv
    --script ${data}/frame_rate.script)
  set_tests_properties(gui_shot_frame_rate_${hz} PROPERTIES FIXTURES_REQUIRED gui_frame_rate_${hz}_clean
    ENVIRONMENT "KINHAPTICS_GUI_FRAME_HZ=${hz}")
endforeach()
kinhaptics_class_check(FrameRate "gui_shot_frame_rate_8;gui_shot_frame_rate_60")
# Each of the five-bar's four working modes chosen from the panel (`set fivebar.working_mode`, what a click on
# its radio does) at the default scene's start; the compare trial with the ghost's rows; a broken scene's
# banner; the `close` cases with names and every case's points; at 1280 x 720 and 1920 x 1080.
set(CLASS_SHOTS "")
foreach(size 1280x720 1920x1080)
  foreach(wm "1,1" "1,-1" "-1,1" "-1,-1")
    string(REPLACE "," "_" wm_name ${wm})
    string(REPLACE "-" "m" wm_name ${wm_name})
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/working_mode_${wm_name}.script
      "# The five-bar's working mode (${wm}) by its panel radio, at the default scene's start.\npanels fivebar\nwait 0.3\nset fivebar.working_mode ${wm}\nwait 0.4\n")
    kinhaptics_gui_shot(working_mode_${wm_name}_${size} --frames 3 --size ${size}
      --script ${CMAKE_CURRENT_BINARY_DIR}/working_mode_${wm_name}.script)
    list(APPEND CLASS_SHOTS gui_shot_working_mode_${wm_name}_${size})
  endforeach()
  add_test(NAME gui_class_compare_${size}_clean COMMAND ${CMAKE_COMMAND} -E rm -f ${shots}/class_compare_${size}.csv)
  set_tests_properties(gui_class_compare_${size}_clean PROPERTIES FIXTURES_SETUP gui_class_compare_${size}_clean)
  kinhaptics_gui_shot(class_compare_${size} ${PROJECT_SOURCE_DIR}/scenes/lesson_fivebar_dynamic.toml --frames 3
    --size ${size} --results ${shots}/class_compare_${size}.csv --script ${data}/class_compare.script)
  set_tests_properties(gui_shot_class_compare_${size} PROPERTIES FIXTURES_REQUIRED gui_class_compare_${size}_clean)
  kinhaptics_gui_shot(class_broken_${size} --frames 3 --size ${size} --script ${CMAKE_CURRENT_BINARY_DIR}/broken_load.script)
  foreach(m serial fivebar)
    kinhaptics_gui_shot(class_close_${m}_${size} --frames 3 --size ${size} --script ${data}/class_close_${m}.script)
    list(APPEND CLASS_SHOTS gui_shot_class_close_${m}_${size})
  endforeach()
  list(APPEND CLASS_SHOTS gui_shot_class_compare_${size} gui_shot_class_broken_${size})
endforeach()
kinhaptics_class_check(WorkingModes "${CLASS_SHOTS}")
kinhaptics_class_check(GhostTrials "${CLASS_SHOTS}")
kinhaptics_class_check(ErrorBanner "${CLASS_SHOTS}")
kinhaptics_class_check(LabelsApart "${CLASS_SHOTS}")
kinhaptics_class_check(NoTooltip "${CLASS_SHOTS};gui_shot_frame_rate_8;gui_shot_frame_rate_60")
