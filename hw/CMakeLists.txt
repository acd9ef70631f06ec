# roughscan_hw: real camera (V4L2 via OpenCV), pan/tilt (serial), laser switch,
# record/replay, calibration. Implements the core's SensorHead; core never sees these types.
add_library(roughscan_hw
  auto_exposure.cpp
  camera.cpp
  camera_calibration.cpp
  config.cpp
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
  PUBLIC roughscan_core
  PRIVATE opencv_videoio opencv_imgcodecs opencv_calib3d OpenImageIO::OpenImageIO
          nlohmann_json::nlohmann_json Threads::Threads roughscan_warnings)
install(TARGETS roughscan_hw EXPORT roughscanTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/roughscan/hw
  FILES_MATCHING PATTERN "*.hpp")
