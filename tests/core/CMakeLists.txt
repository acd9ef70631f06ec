# GoogleTest suites for core/ (one file per concept, suite named after it).
roughscan_add_test(line_fit_test SOURCES line_fit_test.cpp LIBS roughscan_core)
roughscan_add_test(multiscale_variance_test SOURCES multiscale_variance_test.cpp LIBS roughscan_core)
roughscan_add_test(snn_filter_test SOURCES snn_filter_test.cpp LIBS roughscan_core)
roughscan_add_test(csc_segmenter_test SOURCES csc_segmenter_test.cpp LIBS roughscan_core)
roughscan_add_test(mosaic_test SOURCES mosaic_test.cpp LIBS roughscan_core)
roughscan_add_test(navigator_test SOURCES navigator_test.cpp LIBS roughscan_core)
roughscan_add_test(traversability_map_test SOURCES traversability_map_test.cpp LIBS roughscan_core opencv_imgcodecs)
roughscan_add_test(region_labeller_test SOURCES region_labeller_test.cpp LIBS roughscan_core)
