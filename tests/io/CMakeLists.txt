# GoogleTest suites for io/ (one file per concept, suite named after it).
# The PNG encoder against OpenCV's decoder (an independent reader), and the media module
# loaded on first use.
roughscan_add_test(png_write_test SOURCES png_write_test.cpp LIBS roughscan_io opencv_imgcodecs)
roughscan_add_test(media_test SOURCES media_test.cpp LIBS roughscan_io)
# The OpenEXR header walk that refuses corrupt size fields before OpenEXR allocates them.
roughscan_add_test(exr_check_test SOURCES exr_check_test.cpp LIBS roughscan_io)
