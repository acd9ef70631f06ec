# Reliability suites (issue 9): the fuzz harnesses replayed on their corpus and regressions,
# the bad-input catalogue and the determinism checks through the real `roughscan`
# executable, and the numerical guards of the core and the report.

# One replay binary per fuzz target (each harness defines LLVMFuzzerTestOneInput).
function(roughscan_add_fuzz_replay name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  roughscan_add_test(fuzz_replay_${name}_test
    SOURCES fuzz_replay_test.cpp ${PROJECT_SOURCE_DIR}/fuzz/${name}_fuzzer.cpp
    LIBS ${ARG_LIBS})
  target_compile_definitions(fuzz_replay_${name}_test PRIVATE FUZZ_TARGET="${name}_fuzzer")
endfunction()
roughscan_add_fuzz_replay(scenario_loader LIBS roughscan_scenario)
roughscan_add_fuzz_replay(profile_csv LIBS roughscan_measure_verbs nlohmann_json::nlohmann_json)
roughscan_add_fuzz_replay(ptu_reply LIBS roughscan_hw)
roughscan_add_fuzz_replay(recording LIBS roughscan_hw)

# The bad-input catalogue and the determinism checks run the real executable.
roughscan_add_test(bad_input_catalogue_test SOURCES bad_input_catalogue_test.cpp)
roughscan_add_test(determinism_test SOURCES determinism_test.cpp LIBS nlohmann_json::nlohmann_json)
# Numerical guards: the core pipeline, the scorer and the report in-process, plus one run.
roughscan_add_test(numerical_guards_test SOURCES numerical_guards_test.cpp LIBS roughscan_scenario)
# Reproducible files (every verb's folder hashed) and the fault catalogue (issue 19).
roughscan_add_test(reproducible_files_test SOURCES reproducible_files_test.cpp LIBS nlohmann_json::nlohmann_json)
roughscan_add_test(fault_test SOURCES fault_test.cpp LIBS nlohmann_json::nlohmann_json)
# Bad heightmap files: the heightmap fuzzer's seed corpus, made by hw::WriteImage, and
# every cut of it refused with one line.
roughscan_add_test(heightmap_corpus_test SOURCES heightmap_corpus_test.cpp LIBS roughscan_hw)
roughscan_add_fuzz_replay(heightmap LIBS roughscan_sim)
# Every verb of the executable once (the suite the sanitize build runs `roughscan` with).
roughscan_add_test(verbs_test SOURCES verbs_test.cpp LIBS nlohmann_json::nlohmann_json)
foreach(t verbs_test bad_input_catalogue_test determinism_test numerical_guards_test reproducible_files_test fault_test heightmap_corpus_test)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR})
  add_dependencies(${t} roughscan)
endforeach()
