# figures/: every figure and picture encoding: the figure module (Cairo's image, SVG and PDF surfaces, text
# through Pango), the palette and legend the GUI shares, the PNG writer (libdeflate), and the figures the
# verbs draw: workspace maps, trajectories, the paper's line figures and drawings, compare and report plots.
# kinhaptics_figures: the library (no GUI); cli/ draws through it and gui/ encodes its screenshots with it.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg cairo-pdf pangocairo)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)  # PNG encoding (png_file.cpp)

add_library(kinhaptics_figures STATIC
  src/figure.cpp
  src/png_file.cpp
  src/map_image.cpp
  src/trajectory_plot.cpp
  src/compare_plot.cpp
  src/report_plot.cpp
  src/paper_plot.cpp
)
add_library(kinhaptics::figures ALIAS kinhaptics_figures)
target_include_directories(kinhaptics_figures PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kinhaptics_figures
  PUBLIC kinhaptics::scenes kinhaptics::evaluation kinhaptics::mechanisms
  PRIVATE kinhaptics::options PkgConfig::CAIRO PkgConfig::LIBDEFLATE)
