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
# `roughscan` is the dispatcher (app/dispatch.hpp); the full program is under libexec, not on
# PATH, and every verb reaches it from bin/.
file(GLOB_RECURSE full_program ${prefix}/*/roughscan-full)
if(NOT full_program OR EXISTS ${prefix}/bin/roughscan-full)
  message(FATAL_ERROR "install_test: roughscan-full is not installed apart from bin/ (found: ${full_program})")
endif()
run_step("installed roughscan --version" ${prefix}/bin/roughscan --version)
if(NOT step_output MATCHES "^[0-9]+\\.[0-9]+\\.[0-9]+\n$")
  message(FATAL_ERROR "install_test: roughscan --version printed: ${step_output}")
endif()
# `analyze` in the dispatcher itself, from a file.
set(profile "x_m,z_m\n")
foreach(i RANGE 39)
  math(EXPR z "(${i} * 7) % 11")
  string(APPEND profile "${i}e-3,${z}e-4\n")
endforeach()
file(WRITE ${WORK_DIR}/profile.csv "${profile}")
run_step("installed roughscan analyze" ${prefix}/bin/roughscan analyze ${WORK_DIR}/profile.csv
         --scales-m 0.005 --format csv)
if(NOT step_output MATCHES "^profile,detrend,scale_m,.*\n.*profile.csv,ls,0.005,")
  message(FATAL_ERROR "install_test: roughscan analyze printed: ${step_output}")
endif()
# A run with its figures: the full program finds the installed figure script from libexec/.
run_step("installed roughscan run" ${prefix}/bin/roughscan run ${SOURCE_DIR}/scenarios/quickstart.yaml
         --frames 2 --quiet --out ${WORK_DIR}/run)
execute_process(COMMAND /usr/bin/python3 -c "import matplotlib" RESULT_VARIABLE no_matplotlib
                OUTPUT_QUIET ERROR_QUIET)
if(NOT EXISTS ${WORK_DIR}/run/report.json OR
   (no_matplotlib EQUAL 0 AND NOT EXISTS ${WORK_DIR}/run/figures/multiscale_std.png))
  message(FATAL_ERROR "install_test: the installed roughscan run wrote no report or no figures")
endif()
# A sweep: its runs are child processes of the full program (/proc/self/exe).
file(WRITE ${WORK_DIR}/sweep.yaml "base: ${SOURCE_DIR}/scenarios/quickstart.yaml
name: install_check
seeds: [1]
set:
  frames: 2
  terrain.size_m: [1.0, 0.6]
axes:
  sensor.laser.power_mw: [5, 10]
")
run_step("installed roughscan sweep" ${prefix}/bin/roughscan sweep ${WORK_DIR}/sweep.yaml
         --out ${WORK_DIR}/sweep --jobs 1)
file(STRINGS ${WORK_DIR}/sweep/sweep.csv sweep_rows)
list(LENGTH sweep_rows sweep_lines)
if(NOT sweep_lines EQUAL 3)
  message(FATAL_ERROR "install_test: the installed sweep's sweep.csv has ${sweep_lines} lines, not 3")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
message(STATUS "install_test: ok")
