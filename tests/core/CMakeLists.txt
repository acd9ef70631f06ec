# GoogleTest suites for core/ (one file per concept, suite named after it).
roughscan_add_test(snn_filter_test SOURCES snn_filter_test.cpp LIBS roughscan_core)
roughscan_add_test(csc_segmenter_test SOURCES csc_segmenter_test.cpp LIBS roughscan_core)
