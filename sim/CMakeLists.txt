# roughscan_sim: terrain synthesis, Embree ray tracing, sensor + platform models, ground
# truth. Embree is PRIVATE: no Embree type leaks through a public header.
add_library(roughscan_sim
  camera_model.cpp
  camera_optics.cpp
  exposure.cpp
  fbm.cpp
  ground_truth.cpp
  heightfield_caster.cpp
  platform_kinematics.cpp
  render_pass.cpp
  simulator.cpp
  surface_models.cpp
  terrain.cpp
  world.cpp
)
add_library(roughscan::sim ALIAS roughscan_sim)

# roughscan_sim_layout: the seeded path layouts (sim/path_layout.hpp), plain geometry on
# core only, so that the scenario loader (roughscan_scenario, no simulator library) can
# draw them and derive the start pose.
add_library(roughscan_sim_layout STATIC path_layout.cpp)
set_target_properties(roughscan_sim_layout PROPERTIES EXPORT_NAME sim_layout
  OUTPUT_NAME roughscan_sim_layout POSITION_INDEPENDENT_CODE ON)
target_include_directories(roughscan_sim_layout PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roughscan>)
target_link_libraries(roughscan_sim_layout PUBLIC roughscan_core PRIVATE roughscan_warnings)
install(TARGETS roughscan_sim_layout EXPORT roughscanTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
set_target_properties(roughscan_sim PROPERTIES EXPORT_NAME sim OUTPUT_NAME roughscan_sim)
target_include_directories(roughscan_sim PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roughscan>)
target_link_libraries(roughscan_sim
  PUBLIC roughscan_core roughscan_sim_layout
  PRIVATE embree TBB::tbb roughscan_io roughscan_warnings)
install(TARGETS roughscan_sim EXPORT roughscanTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/roughscan/sim
  FILES_MATCHING PATTERN "*.hpp" PATTERN "detail" EXCLUDE)
