# roughscan_core: the measuring method and navigation. Eigen + OpenCV only (DESIGN.md §2).
add_library(roughscan_core
  calibration.cpp
  config_schema.cpp
  frame_difference.cpp
  ground_motion.cpp
  ground_rectifier.cpp
  line_fit.cpp
  motion_estimator.cpp
  multiscale_variance.cpp
  pipeline.cpp
  profile_despiker.cpp
  running_average.cpp
  stripe_extractor.cpp
  stripe_window.cpp
  triangulation.cpp
  processing_config.cpp
  surface_class.cpp
  snn_filter.cpp
  csc_segmenter.cpp
  mosaic.cpp
  survey.cpp
  region_labeller.cpp
  traversability_map.cpp
  navigator.cpp
)
add_library(roughscan::core ALIAS roughscan_core)
set_target_properties(roughscan_core PROPERTIES EXPORT_NAME core OUTPUT_NAME roughscan_core)
target_include_directories(roughscan_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roughscan>)
target_link_libraries(roughscan_core
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc
  PRIVATE roughscan_warnings)
install(TARGETS roughscan_core EXPORT roughscanTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/roughscan/core
  FILES_MATCHING PATTERN "*.hpp")

# Surface classification and experiment analysis (templates, colour cue, change points).
target_sources(roughscan_core PRIVATE
  change_point.cpp
  colour_cue.cpp
  surface_classifier.cpp
  template_database.cpp
)
