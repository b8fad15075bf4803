# scenes/: study-case files, the headless runner, results, reports and figures.
# kinhaptics_scenes: the library (no GUI). The command line's verbs and kinhaptics-headless live in cli/.

# scenes/default.toml is compiled in (DefaultScene()); reconfigure when it changes.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/default.toml KINHAPTICS_DEFAULT_SCENE_TEXT)
set(KINHAPTICS_SCENES_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/default.toml)
configure_file(src/default_scene.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp @ONLY)

add_library(kinhaptics_scenes STATIC
  src/scene.cpp
  src/params.cpp
  src/runner.cpp
  src/lesson_check.cpp
  src/compare.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp
)
add_library(kinhaptics::scenes ALIAS kinhaptics_scenes)
target_include_directories(kinhaptics_scenes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kinhaptics_scenes
  PUBLIC kinhaptics::evaluation kinhaptics::text kinhaptics::haptics kinhaptics::engine kinhaptics::mechanisms
  PRIVATE kinhaptics::options PkgConfig::TOMLPP nlohmann_json::nlohmann_json)
