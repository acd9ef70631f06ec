# `cmake --install` into a fresh prefix, then configure, build and run the consumer project
# (tests/consumer) against it with find_package(roughscan). Run by ctest as
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -P install_test.cmake
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "install_test: ${var} is not set")
  endif()
endforeach()

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install_test: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
run_step("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# The prefix holds the CLI, the package, the public headers, and no Embree header.
foreach(f bin/roughscan include/roughscan/core/measure/pipeline.hpp include/roughscan/sim/simulator.hpp
          include/roughscan/hw/replay.hpp share/roughscan/scripts/figures.py)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "install_test: ${prefix}/${f} was not installed")
  endif()
endforeach()
file(GLOB_RECURSE config ${prefix}/*/roughscanConfig.cmake)
if(NOT config)
  message(FATAL_ERROR "install_test: no roughscanConfig.cmake under ${prefix}")
endif()
file(GLOB_RECURSE sim_headers ${prefix}/include/roughscan/sim/*.hpp)
foreach(h IN LISTS sim_headers)
  file(STRINGS ${h} embree REGEX "#[ \t]*include[ \t]*[<\"]embree")
  if(embree)
    message(FATAL_ERROR "install_test: installed ${h} includes Embree")
  endif()
endforeach()

# A project outside the tree finds the package and links the libraries.
run_step("configure the consumer" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/consumer
         -B ${WORK_DIR}/build -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
run_step("build the consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/build -j1)
run_step("run the consumer" ${WORK_DIR}/build/consumer)
if(NOT step_output MATCHES "^ok")
  message(FATAL_ERROR "install_test: consumer printed: ${step_output}")
endif()
if(NOT EXISTS ${WORK_DIR}/build/consumer_all)
  message(FATAL_ERROR "install_test: the package did not provide roughscan::sim and roughscan::hw")
endif()
run_step("run consumer_all" ${WORK_DIR}/build/consumer_all)
if(NOT step_output MATCHES "^ok")
  message(FATAL_ERROR "install_test: consumer_all printed: ${step_output}")
endif()
# The installed CLI runs, and loads the installed image module (lib*/roughscan/, found from
# bin/ before the build tree's): `render` writes an EXR depth map through it.
run_step("installed roughscan --help" ${prefix}/bin/roughscan --help)
file(GLOB_RECURSE media_module ${prefix}/*/libroughscan_media.so)
if(NOT media_module)
  message(FATAL_ERROR "install_test: no libroughscan_media.so under ${prefix}")
endif()
run_step("installed roughscan render" ${prefix}/bin/roughscan render
         ${SOURCE_DIR}/scenarios/quickstart.yaml --frames 1 --out ${WORK_DIR}/render)
if(NOT EXISTS ${WORK_DIR}/render/depth_000000.exr)
  message(FATAL_ERROR "install_test: the installed roughscan wrote no depth map")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
message(STATUS "install_test: ok")
