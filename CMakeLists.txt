cmake_minimum_required(VERSION 3.25)
project(roughscan VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the core has per-frame latency budgets (docs/design.md §8).
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ROUGHSCAN_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ROUGHSCAN_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(ROUGHSCAN_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(ROUGHSCAN_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
# Parts can be left out, e.g. to build only the core for a robot's computer.
option(ROUGHSCAN_WITH_SIM "Build the simulator (sim/, needs Embree)" ON)
option(ROUGHSCAN_WITH_HW "Build the hardware backend (hw/)" ON)
option(ROUGHSCAN_WITH_APP "Build the roughscan command line (needs sim and hw)" ON)
include(cmake/Python.cmake)
if(ROUGHSCAN_WITH_APP AND NOT (ROUGHSCAN_WITH_SIM AND ROUGHSCAN_WITH_HW))
  message(FATAL_ERROR "ROUGHSCAN_WITH_APP needs ROUGHSCAN_WITH_SIM and ROUGHSCAN_WITH_HW")
endif()

include(GNUInstallDirs)

# Warnings for every target of this project (not for imported ones).
add_library(roughscan_warnings INTERFACE)
target_compile_options(roughscan_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-deprecated-enum-enum-conversion)
# GCC's -Wpsabi note ("the ABI for passing parameters with 32-byte alignment has changed in
# GCC 4.6") is printed for core/base/lanes.hpp's AVX vector arguments, which never cross a
# library boundary (see the header); in a first build's output it looked like a failure.
target_compile_options(roughscan_warnings INTERFACE $<$<CXX_COMPILER_ID:GNU>:-Wno-psabi>)
install(TARGETS roughscan_warnings EXPORT roughscanTargets)

# Sanitizers (the `sanitize` preset): every target of the project, libraries and tests.
# UBSan findings abort (no recovery) so a test fails instead of printing and passing.
if(ROUGHSCAN_SANITIZE OR ROUGHSCAN_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer (the `fuzz` preset, clang only): coverage instrumentation of every library the
# fuzz targets link; the targets themselves link the fuzzer's main (fuzz/CMakeLists.txt).
if(ROUGHSCAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ROUGHSCAN_FUZZ needs clang (cmake --preset fuzz), got ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(embree 3 REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)

# The dependency direction is sim -> core <- hw, eval -> core, sim; app wires them
# (docs/design.md §2).
include(cmake/CheckLayering.cmake)
roughscan_check_layering()
include(cmake/Precompile.cmake)
include(cmake/BuildSpeed.cmake)

add_subdirectory(core)
set(roughscan_product_dirs core)
# io/: the silent PNG decode check both image readers (sim, hw) use.
if(ROUGHSCAN_WITH_SIM OR ROUGHSCAN_WITH_HW)
  add_subdirectory(io)
  list(APPEND roughscan_product_dirs io)
endif()
if(ROUGHSCAN_WITH_SIM)
  add_subdirectory(sim)
  list(APPEND roughscan_product_dirs sim)
endif()
if(ROUGHSCAN_WITH_HW)
  add_subdirectory(hw)
  list(APPEND roughscan_product_dirs hw)
endif()
# eval/ scores runs against the simulator's truth: it needs sim.
if(ROUGHSCAN_WITH_SIM)
  add_subdirectory(eval)
  list(APPEND roughscan_product_dirs eval)
endif()
if(ROUGHSCAN_WITH_APP)
  add_subdirectory(app)
  list(APPEND roughscan_product_dirs app)
endif()
if(ROUGHSCAN_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()
# Each library's precompiled headers (cmake/Precompile.cmake): what most of its sources include.
if(ROUGHSCAN_WITH_SIM)
  roughscan_precompile(roughscan_sim <opencv2/core.hpp> <Eigen/Geometry> <random>)
endif()
if(ROUGHSCAN_WITH_HW)
  roughscan_precompile(roughscan_hw <opencv2/core.hpp> <Eigen/Geometry>)
endif()
if(ROUGHSCAN_WITH_APP)
  roughscan_precompile(roughscan_sweep <nlohmann/json.hpp> <yaml-cpp/yaml.h>)
  roughscan_precompile(roughscan_scenario <opencv2/core.hpp> <Eigen/Geometry> <nlohmann/json.hpp>)
  roughscan_precompile(roughscan_app <opencv2/core.hpp> <Eigen/Geometry> <nlohmann/json.hpp>)
endif()

# Unity builds (cmake/BuildSpeed.cmake) of every library and executable of the product's
# folders (tests, benchmarks and fuzzers are one source per binary).
foreach(dir IN LISTS roughscan_product_dirs)
  get_property(dir_targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS dir_targets)
    get_target_property(type ${target} TYPE)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      roughscan_unity(${target})
    endif()
  endforeach()
endforeach()

if(ROUGHSCAN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ROUGHSCAN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  if(NOT ROUGHSCAN_BUILD_TESTS)
    enable_testing()
  endif()
  add_subdirectory(bench)
endif()

# The Python module (python/, docs/python.md), after the tests so its pytest is registered.
if(ROUGHSCAN_PYTHON)
  add_subdirectory(python)
  roughscan_unity(roughscan_python)
endif()

# Installed CMake package: find_package(roughscan) gives roughscan::core, ::sim, ::hw.
include(CMakePackageConfigHelpers)
install(EXPORT roughscanTargets NAMESPACE roughscan:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/roughscan)
configure_package_config_file(cmake/roughscanConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/roughscanConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/roughscan)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/roughscanConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/roughscanConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/roughscanConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/roughscan)
install(DIRECTORY assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/roughscan/assets)
