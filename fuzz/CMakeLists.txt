# libFuzzer targets (ROUGHSCAN_FUZZ=ON with clang: `cmake --preset fuzz`). Each target has
#   FuzzTest.<name>.short        a short fuzzing run (ROUGHSCAN_FUZZ_SECONDS, fixed seed)
#                                starting from the seed corpus fuzz/corpus/<name>/
#   FuzzTest.<name>.regressions  every input in fuzz/corpus/<name>/ and
#                                fuzz/regressions/<name>/ once (crashes found earlier)
# New inputs of a short run go to <build>/fuzz/corpus/<name>/, never into the source tree.
# The same harnesses replay the corpus and regressions in the normal build
# (tests/reliability/, FuzzReplayTest). Longer runs: docs/reliability.md.
set(ROUGHSCAN_FUZZ_SECONDS 20 CACHE STRING "Seconds of each fuzzer's short run under ctest")

function(roughscan_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} roughscan_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${work})
  set(replay ${seeds})
  if(IS_DIRECTORY ${regressions})
    list(APPEND replay ${regressions})
  endif()
  # -timeout: one input taking longer than 10 s is a finding (a hang); -rss_limit_mb: so
  # is an input that makes the reader allocate more than 2 GB.
  add_test(NAME FuzzTest.${name}.short
    COMMAND ${name} -seed=1 -max_total_time=${ROUGHSCAN_FUZZ_SECONDS} -timeout=10
            -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1
            -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${name}- ${work} ${seeds})
  add_test(NAME FuzzTest.${name}.regressions
    COMMAND ${name} -runs=0 -timeout=10 -rss_limit_mb=2048 ${replay})
  set_tests_properties(FuzzTest.${name}.short PROPERTIES
    TIMEOUT 300 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1")
  set_tests_properties(FuzzTest.${name}.regressions PROPERTIES TIMEOUT 120)
endfunction()

if(TARGET roughscan_scenario)
  roughscan_add_fuzzer(scenario_loader_fuzzer LIBS roughscan_scenario)
endif()
if(TARGET roughscan_measure_verbs)
  roughscan_add_fuzzer(profile_csv_fuzzer LIBS roughscan_measure_verbs nlohmann_json::nlohmann_json)
endif()
if(TARGET roughscan_sim)
  roughscan_add_fuzzer(heightmap_fuzzer LIBS roughscan_sim)
endif()
if(TARGET roughscan_hw)
  roughscan_add_fuzzer(ptu_reply_fuzzer LIBS roughscan_hw)
  roughscan_add_fuzzer(recording_fuzzer LIBS roughscan_hw)
endif()
