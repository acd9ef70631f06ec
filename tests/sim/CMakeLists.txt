# GoogleTest suites for sim/ (one file per concept, suite named after it).
roughscan_add_test(fbm_test SOURCES fbm_test.cpp LIBS roughscan_sim)
roughscan_add_test(camera_model_test SOURCES camera_model_test.cpp LIBS roughscan_sim)
roughscan_add_test(camera_optics_test SOURCES camera_optics_test.cpp LIBS roughscan_sim roughscan_core_measure)
roughscan_add_test(terrain_test SOURCES terrain_test.cpp LIBS roughscan_sim OpenImageIO::OpenImageIO)
roughscan_add_test(simulator_test SOURCES simulator_test.cpp LIBS roughscan_sim OpenImageIO::OpenImageIO TBB::tbb)
roughscan_add_test(heightfield_caster_test SOURCES heightfield_caster_test.cpp LIBS roughscan_sim embree)
roughscan_add_test(path_layout_test SOURCES path_layout_test.cpp LIBS roughscan_sim)
