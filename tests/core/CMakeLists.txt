# GoogleTest suites for core/ (one file per concept, suite named after it).
roughscan_add_test(line_fit_test SOURCES line_fit_test.cpp LIBS roughscan_core)
roughscan_add_test(multiscale_variance_test SOURCES multiscale_variance_test.cpp LIBS roughscan_core)
roughscan_add_test(snn_filter_test SOURCES snn_filter_test.cpp LIBS roughscan_core)
roughscan_add_test(csc_segmenter_test SOURCES csc_segmenter_test.cpp LIBS roughscan_core)
