# roughscan_core: the measuring method and navigation, Eigen + OpenCV only
# (docs/design.md §2). Five sub-libraries by concern, one folder each; the only allowed
# dependencies between them are the arrows below, checked at configure time
# (cmake/CheckLayering.cmake) and at test time (tests/app/layering_test.cpp):
#
#   base <- measure <- navigation
#   base <- classify
#   base <- survey  <- navigation
#
# roughscan_core (roughscan::core) is the umbrella target that links all five.

# roughscan_core_add(NAME [STD_ONLY] SOURCES... DEPS ...): one sub-library of core/;
# STD_ONLY: its sources use the C++ standard library alone (no Eigen, no OpenCV).
function(roughscan_core_add name)
  cmake_parse_arguments(ARG "STD_ONLY" "" "SOURCES;DEPS" ${ARGN})
  set(target roughscan_core_${name})
  add_library(${target} ${ARG_SOURCES})
  add_library(roughscan::core_${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME core_${name} OUTPUT_NAME ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roughscan>)
  if(ARG_STD_ONLY)
    target_link_libraries(${target} PUBLIC ${ARG_DEPS} PRIVATE roughscan_warnings)
  else()
    target_link_libraries(${target}
      PUBLIC ${ARG_DEPS} Eigen3::Eigen opencv_core opencv_imgproc
      PRIVATE roughscan_warnings)
  endif()
  install(TARGETS ${target} EXPORT roughscanTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  # The headers of the folder (a part of a folder, measure_profile, has none of its own).
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${name})
    install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${name}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/roughscan/core/${name}
      FILES_MATCHING PATTERN "*.hpp")
  endif()
  if(NOT ARG_STD_ONLY)
    roughscan_precompile(${target} <opencv2/core.hpp> <Eigen/Core> <Eigen/Geometry>)
  endif()
endfunction()

# Base types: frames, calibration, the sensor-head and platform interfaces, config schema,
# surface classes, shared numerics.
roughscan_core_add(base SOURCES
  base/calibration.cpp
  base/config_schema.cpp
  base/surface_class.cpp
)

# The numerics of one profile (line fits, multiscale variance, noise floor and intervals,
# profile parameters): part of core/measure/ (same folder and layering), a target of its own
# on the C++ standard library alone, so that `roughscan-analyze` links no OpenCV. Its
# sources include only header-only core/base/ files (choice, math, median, lanes).
roughscan_core_add(measure_profile STD_ONLY SOURCES
  measure/line_fit.cpp
  measure/multiscale_variance.cpp
  measure/noise_floor.cpp
  measure/profile_parameters.cpp
)

# The measuring pipeline: motion, difference, stripe, triangulation, running average, the
# exposure controller the backends' cameras run, and (through measure_profile) the
# multiscale variance.
roughscan_core_add(measure DEPS roughscan_core_base roughscan_core_measure_profile SOURCES
  measure/exposure_control.cpp
  measure/frame_difference.cpp
  measure/frame_loop.cpp
  measure/ground_motion.cpp
  measure/ground_rectifier.cpp
  measure/laser_colour.cpp
  measure/line_survival.cpp
  measure/motion_estimator.cpp
  measure/occlusion_correction.cpp
  measure/pipeline.cpp
  measure/processing_config.cpp
  measure/profile_despiker.cpp
  measure/running_average.cpp
  measure/stray_rows.cpp
  measure/stripe_extractor.cpp
  measure/stripe_window.cpp
  measure/triangulation.cpp
  measure/window_alignment.cpp
)

# Surface classification: templates, colour cue, change points.
roughscan_core_add(classify DEPS roughscan_core_base SOURCES
  classify/change_point.cpp
  classify/colour_cue.cpp
  classify/surface_classifier.cpp
  classify/template_database.cpp
)

# Survey and segmentation: pan/tilt survey, mosaic, SNN filter, CSC segmentation.
roughscan_core_add(survey DEPS roughscan_core_base SOURCES
  survey/csc_segmenter.cpp
  survey/mosaic.cpp
  survey/snn_filter.cpp
  survey/survey.cpp
)

# Traversability and navigation: region labels, the map, the navigator.
roughscan_core_add(navigation DEPS roughscan_core_base roughscan_core_measure roughscan_core_survey SOURCES
  navigation/ground_roughness.cpp
  navigation/navigation_behaviour.cpp
  navigation/navigator.cpp
  navigation/path_follower.cpp
  navigation/region_labeller.cpp
  navigation/traversability_map.cpp
)

# The umbrella: everything of core/.
add_library(roughscan_core INTERFACE)
add_library(roughscan::core ALIAS roughscan_core)
set_target_properties(roughscan_core PROPERTIES EXPORT_NAME core)
target_link_libraries(roughscan_core INTERFACE roughscan_core_base roughscan_core_measure
  roughscan_core_classify roughscan_core_survey roughscan_core_navigation)
install(TARGETS roughscan_core EXPORT roughscanTargets)
