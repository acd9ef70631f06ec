# GoogleTest suites for hw/ (one file per concept, suite named after it).
# The PTU emulator (a pty speaking the FLIR protocol) is shared with the fuzz/reliability tests.
add_library(roughscan_ptu_emulator STATIC ptu_emulator.cpp)
target_include_directories(roughscan_ptu_emulator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roughscan_ptu_emulator PUBLIC Threads::Threads util PRIVATE roughscan_warnings)

roughscan_add_test(ptu_protocol_test SOURCES ptu_protocol_test.cpp LIBS roughscan_hw)
roughscan_add_test(pan_tilt_unit_test SOURCES pan_tilt_unit_test.cpp LIBS roughscan_hw roughscan_ptu_emulator)
roughscan_add_test(laser_switch_test SOURCES laser_switch_test.cpp LIBS roughscan_hw util)
roughscan_add_test(auto_exposure_test SOURCES auto_exposure_test.cpp LIBS roughscan_hw)
roughscan_add_test(recording_test SOURCES recording_test.cpp LIBS roughscan_hw opencv_core)
