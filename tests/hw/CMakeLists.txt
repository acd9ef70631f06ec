# GoogleTest suites for hw/ (one file per concept, suite named after it).
# The PTU emulator (a pty speaking the FLIR protocol) is shared with the fuzz/reliability tests.
add_library(roughscan_ptu_emulator STATIC ptu_emulator.cpp)
target_include_directories(roughscan_ptu_emulator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roughscan_ptu_emulator PUBLIC Threads::Threads util PRIVATE roughscan_warnings)

roughscan_add_test(ptu_protocol_test SOURCES ptu_protocol_test.cpp LIBS roughscan_hw)
roughscan_add_test(pan_tilt_unit_test SOURCES pan_tilt_unit_test.cpp LIBS roughscan_hw roughscan_ptu_emulator)
# The real head's survey with the unit unplugged mid-way (the fault catalogue).
roughscan_add_test(sensor_head_test SOURCES sensor_head_test.cpp LIBS roughscan_hw roughscan_ptu_emulator opencv_core)
roughscan_add_test(laser_switch_test SOURCES laser_switch_test.cpp LIBS roughscan_hw util)
roughscan_add_test(recording_test SOURCES recording_test.cpp LIBS roughscan_hw opencv_core)
# Calibration truth images (a chessboard, a stripe on a plane) rendered analytically
# through core::Calibration's pinhole: a test helper on core/base alone, so hw's tests
# depend on no sim/ source and run in a build without the simulator.
add_library(roughscan_calibration_target STATIC calibration_target.cpp)
target_include_directories(roughscan_calibration_target PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roughscan_calibration_target PUBLIC roughscan_core_base opencv_core
  PRIVATE roughscan_warnings)
roughscan_add_test(camera_calibration_test
  SOURCES camera_calibration_test.cpp LIBS roughscan_hw roughscan_calibration_target opencv_core)
roughscan_add_test(laser_calibration_test
  SOURCES laser_calibration_test.cpp LIBS roughscan_hw roughscan_calibration_target opencv_core)
roughscan_add_test(calibration_file_test SOURCES calibration_file_test.cpp LIBS roughscan_core yaml-cpp opencv_core)
roughscan_add_test(camera_test SOURCES camera_test.cpp LIBS roughscan_hw opencv_videoio opencv_core)
roughscan_add_test(camera_format_test SOURCES camera_format_test.cpp LIBS roughscan_hw opencv_videoio opencv_core)
# Replay against the live simulator, and the hardware verbs' exit codes (need the app).
if(TARGET roughscan_app)
  roughscan_add_test(replay_test SOURCES replay_test.cpp LIBS roughscan_app)
  roughscan_add_test(hw_verbs_test
    SOURCES hw_verbs_test.cpp
    LIBS roughscan_hw roughscan_calibration_target roughscan_ptu_emulator opencv_videoio)
  add_dependencies(hw_verbs_test roughscan)
endif()
