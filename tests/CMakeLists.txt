# One folder per layer, one test file per source file. GUI tests are the only ones that open a window.
add_subdirectory(common)
add_subdirectory(mechanisms)
add_subdirectory(engine)
add_subdirectory(haptics)
add_subdirectory(scenes)
if(KINHAPTICS_BUILD_GUI)
  add_subdirectory(gui)
endif()

# The kinematics verb, through the headless binary.
add_executable(cli_kinematics_test cli/cli_kinematics_test.cpp)
target_link_libraries(cli_kinematics_test PRIVATE kinhaptics::options GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(cli_kinematics_test PRIVATE KINHAPTICS_HEADLESS="$<TARGET_FILE:kinhaptics-headless>")
add_dependencies(cli_kinematics_test kinhaptics-headless)
gtest_discover_tests(cli_kinematics_test DISCOVERY_MODE PRE_TEST)

# The clone is complete: its conventions live in docs/CONVENTIONS.md and nothing points outside the repository.
add_test(NAME docs_self_contained
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/self_contained.cmake)

# The layers' include directions (mechanisms <- engine <- haptics <- scenes <- cli <- gui): none points up.
add_test(NAME layers_include_down
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/layers.cmake)
