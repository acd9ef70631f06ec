# Google Benchmark binaries (docs/design.md §8 budgets). Each also runs under ctest with
# --benchmark_dry_run (one short iteration of every case) so it cannot rot.
add_library(roughscan_bench_main STATIC bench_main.cpp)
target_link_libraries(roughscan_bench_main PUBLIC benchmark::benchmark)

function(roughscan_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} roughscan_bench_main roughscan_warnings)
  add_test(NAME ${name}_dry_run COMMAND ${name} --benchmark_dry_run
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # bench/dry_run.hpp: cases with fixed iteration counts or large scenes shrink.
  set_tests_properties(${name}_dry_run PROPERTIES TIMEOUT 300 LABELS bench
    ENVIRONMENT ROUGHSCAN_BENCH_DRY_RUN=1)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
endfunction()
roughscan_add_benchmark(multiscale_benchmark SOURCES multiscale_benchmark.cpp LIBS roughscan_core)
roughscan_add_benchmark(csc_benchmark SOURCES csc_benchmark.cpp LIBS roughscan_core opencv_ximgproc)
roughscan_add_benchmark(pipeline_benchmark SOURCES pipeline_benchmark.cpp LIBS roughscan_core)
roughscan_add_benchmark(stripe_extractor_benchmark SOURCES stripe_extractor_benchmark.cpp
  LIBS roughscan_core)
roughscan_add_benchmark(exposure_benchmark SOURCES exposure_benchmark.cpp LIBS roughscan_core)
# The simulator's benchmarks (and the survey's, which renders) only exist with the simulator.
if(ROUGHSCAN_WITH_SIM)
  roughscan_add_benchmark(survey_benchmark SOURCES survey_benchmark.cpp
    LIBS roughscan_core roughscan_sim opencv_ximgproc)
  roughscan_add_benchmark(render_benchmark SOURCES render_benchmark.cpp LIBS roughscan_sim TBB::tbb)
  roughscan_add_benchmark(terrain_benchmark SOURCES terrain_benchmark.cpp LIBS roughscan_sim)
endif()
# `roughscan analyze` against the same computation in numpy (bench/analyze_vs_numpy.py):
# under ctest only a small profile, which checks that the two agree and keeps it alive.
if(ROUGHSCAN_WITH_APP)
  add_test(NAME analyze_vs_numpy_dry_run
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/bench/analyze_vs_numpy.py
      --exe $<TARGET_FILE:roughscan> --lean-exe $<TARGET_FILE:roughscan-analyze>
      --samples 20000 --repeats 1
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(analyze_vs_numpy_dry_run PROPERTIES TIMEOUT 120 LABELS bench)
  # What the dispatcher's exec costs a verb (bench/command_cpu.py): under ctest two runs each.
  add_test(NAME command_cpu_dry_run
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/bench/command_cpu.py --repeats 2
      "roughscan-full=$<TARGET_FILE:roughscan-full> --version"
      "roughscan=$<TARGET_FILE:roughscan> --version")
  set_tests_properties(command_cpu_dry_run PROPERTIES TIMEOUT 60 LABELS bench)
endif()
