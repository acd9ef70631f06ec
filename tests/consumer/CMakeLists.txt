# A project outside roughscan that uses the installed package: the install test
# (tests/app/install_test.cmake) configures, builds and runs it against a temporary prefix.
cmake_minimum_required(VERSION 3.25)
project(roughscan_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(roughscan 0.1 REQUIRED COMPONENTS core)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE roughscan::core)

# The simulator and hardware libraries, when the install has them.
if(TARGET roughscan::sim AND TARGET roughscan::hw)
  add_executable(consumer_all all.cpp)
  target_link_libraries(consumer_all PRIVATE roughscan::sim roughscan::hw)
endif()
