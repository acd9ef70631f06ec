# roughscan_io: file checks shared by the simulator's and the hardware's image readers
# (io/png_check.hpp: a PNG decode that keeps libpng's messages off stderr). Depends on
# libpng only, so sim and hw both use it without depending on each other.
find_package(PNG REQUIRED)
add_library(roughscan_io STATIC png_check.cpp)
add_library(roughscan::io ALIAS roughscan_io)
set_target_properties(roughscan_io PROPERTIES EXPORT_NAME io OUTPUT_NAME roughscan_io)
target_include_directories(roughscan_io PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roughscan>)
target_link_libraries(roughscan_io PRIVATE PNG::PNG roughscan_warnings)
install(TARGETS roughscan_io EXPORT roughscanTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
