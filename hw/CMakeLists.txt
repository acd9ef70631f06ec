# roughscan_hw_config: the `hardware:` scenario section (hw/config.hpp) and its checks,
# no device code, so the scenario library validates it without linking roughscan_hw.
add_library(roughscan_hw_config config.cpp)
add_library(roughscan::hw_config ALIAS roughscan_hw_config)
set_target_properties(roughscan_hw_config PROPERTIES EXPORT_NAME hw_config OUTPUT_NAME roughscan_hw_config)
target_include_directories(roughscan_hw_config PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roughscan>)
target_link_libraries(roughscan_hw_config PUBLIC roughscan_core_base PRIVATE roughscan_warnings)
install(TARGETS roughscan_hw_config EXPORT roughscanTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# roughscan_hw: real camera (V4L2 via OpenCV), pan/tilt (serial), laser switch,
# record/replay, calibration. Implements the core's SensorHead; core never sees these types.
add_library(roughscan_hw
  camera.cpp
  camera_format.cpp
  camera_calibration.cpp
  image_io.cpp
  laser_calibration.cpp
  laser_switch.cpp
  pan_tilt_unit.cpp
  ptu_protocol.cpp
  recording.cpp
  replay.cpp
  sensor_head.cpp
  serial_port.cpp
)
add_library(roughscan::hw ALIAS roughscan_hw)
set_target_properties(roughscan_hw PROPERTIES EXPORT_NAME hw OUTPUT_NAME roughscan_hw)
target_include_directories(roughscan_hw PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roughscan>)
target_link_libraries(roughscan_hw
  PUBLIC roughscan_core roughscan_hw_config
  PRIVATE opencv_calib3d nlohmann_json::nlohmann_json Threads::Threads roughscan_io
          roughscan_warnings)
install(TARGETS roughscan_hw EXPORT roughscanTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/roughscan/hw
  FILES_MATCHING PATTERN "*.hpp")
