# evaluation/: the trials: the metrics of one trial (TrialRecorder), the results log, the report and its
# statistics. kinhaptics_evaluation: the library (no GUI, no figures; the report's figure is in figures/).
add_library(kinhaptics_evaluation STATIC
  src/results.cpp
  src/report.cpp
  src/report_stats.cpp
  src/trial_recorder.cpp
)
add_library(kinhaptics::evaluation ALIAS kinhaptics_evaluation)
target_include_directories(kinhaptics_evaluation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kinhaptics_evaluation
  PUBLIC kinhaptics::haptics kinhaptics::text
  PRIVATE kinhaptics::options nlohmann_json::nlohmann_json)
