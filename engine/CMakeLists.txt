# engine/: Bullet btMultiBody models of both linkages, the haptic coupler and the friction overlay.
# Bullet (double precision, -DBT_USE_DOUBLE_PRECISION from pkg-config) stays PRIVATE: the public headers
# expose Eigen types only.
add_library(kinhaptics_engine STATIC
  src/friction_proxy.cpp
  src/contact_free_world.cpp
  src/kinematic_clamp.cpp
  src/multibody_model.cpp
  src/obstacles.cpp
  src/simulation.cpp
)
add_library(kinhaptics::engine ALIAS kinhaptics_engine)
target_include_directories(kinhaptics_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kinhaptics_engine PUBLIC kinhaptics::mechanisms PRIVATE PkgConfig::BULLET kinhaptics::options)
