# roughscan_io: file checks and codecs shared by the simulator's and the hardware's image
# readers and by the app's figures, without loading the heavy image libraries:
#   io/png_check.hpp  a PNG decode that keeps libpng's messages off stderr
#   io/exr_check.hpp  an OpenEXR header walk that refuses sizes the file cannot hold
#   io/png_write.hpp  PNG encoding through libpng (figures, the report's camera frame)
#   io/media.hpp      OpenImageIO, OpenCV's imgcodecs/videoio and ximgproc, behind the
#                     module libroughscan_media.so that it loads with dlopen on first use
# Depends on libpng and OpenCV's core only, so sim and hw both use it without depending on
# each other, and a process that reads no image never loads the ~240 libraries the module
# brings (docs/design.md, "Image and video libraries").
find_package(PNG REQUIRED)
add_library(roughscan_io STATIC png_check.cpp exr_check.cpp png_write.cpp media.cpp)
add_library(roughscan::io ALIAS roughscan_io)
set_target_properties(roughscan_io PROPERTIES EXPORT_NAME io OUTPUT_NAME roughscan_io)
target_include_directories(roughscan_io PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roughscan>)
target_link_libraries(roughscan_io PUBLIC opencv_core PRIVATE PNG::PNG ${CMAKE_DL_LIBS} roughscan_warnings)
install(TARGETS roughscan_io EXPORT roughscanTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# The module. In the build tree it sits where an install puts it relative to bin/
# (<prefix>/lib/roughscan/), so the executable finds it the same way in both.
add_library(roughscan_media MODULE media_module.cpp)
set_target_properties(roughscan_media PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/roughscan)
target_include_directories(roughscan_media PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(roughscan_media PRIVATE OpenImageIO::OpenImageIO opencv_imgcodecs
  opencv_videoio opencv_ximgproc opencv_core roughscan_warnings)
install(TARGETS roughscan_media LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/roughscan)
# Whatever links roughscan_io can load the module: build it first.
add_dependencies(roughscan_io roughscan_media)
target_compile_definitions(roughscan_io PRIVATE
  ROUGHSCAN_MEDIA_RELATIVE="${CMAKE_INSTALL_LIBDIR}/roughscan/libroughscan_media.so"
  ROUGHSCAN_MEDIA_BUILD_PATH="$<TARGET_FILE:roughscan_media>"
  ROUGHSCAN_MEDIA_INSTALL_PATH="${CMAKE_INSTALL_FULL_LIBDIR}/roughscan/libroughscan_media.so")
