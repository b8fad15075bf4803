# text/: what a person hands the program as text: the one reader of input files (scene, results, GUI
# script) and the parser of typed numbers. kinhaptics_text: the library; it includes nothing of kinhaptics.
add_library(kinhaptics_text STATIC
  src/input_file.cpp
  src/number_text.cpp
)
add_library(kinhaptics::text ALIAS kinhaptics_text)
target_include_directories(kinhaptics_text PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kinhaptics_text PRIVATE kinhaptics::options)
