include(GoogleTest)

# Test sources are compiled at -O1 in Release builds (the libraries they test keep -O3): GCC
# spends most of a test source's compile in optimising GoogleTest's expansions and JSON
# accessors, and -O1 compiles them in about two thirds of the time (run_verb_test.cpp 15.4 s
# -> 9.7 s of CPU, scenario_loader_test.cpp 6.2 s -> 4.1 s) while what they exercise is
# unchanged. Speed is measured in bench/, which stays at -O3 (cmake/BuildSpeed.cmake).
add_compile_options($<$<CONFIG:Release>:-O1>)

# The test binaries share one precompiled header (cmake/Precompile.cmake): GoogleTest, OpenCV
# core, Eigen and the standard headers, built once by roughscan_test_pch (a tiny executable,
# so -fPIE like the tests, with their warning flags: -Wpedantic changes a predefined macro
# that GCC checks) and reused by each. The tests' own definitions (ROUGHSCAN_*) stay out.
if(ROUGHSCAN_PCH)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cpp "int main() { return 0; }\n")
  add_executable(roughscan_test_pch ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cpp)
  target_link_libraries(roughscan_test_pch PRIVATE GTest::gtest Eigen3::Eigen opencv_core roughscan_warnings)
  target_precompile_headers(roughscan_test_pch PRIVATE ${ROUGHSCAN_PCH_STANDARD}
    <gtest/gtest.h> <opencv2/core.hpp> <Eigen/Core> <Eigen/Geometry> <random>)
endif()

# roughscan_add_test(NAME SOURCES ... LIBS ...): one GoogleTest binary, tests discovered
# at test time so a broken binary shows as a failing test, not a build break.
function(roughscan_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock roughscan_warnings)
  # Test helpers are included as "tests/<folder>/<helper>.hpp" from the repository root.
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  if(ROUGHSCAN_PCH)
    target_precompile_headers(${name} REUSE_FROM roughscan_test_pch)
  endif()
  target_compile_definitions(${name} PRIVATE
    ROUGHSCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROUGHSCAN_BINARY_DIR="${PROJECT_BINARY_DIR}"
    ROUGHSCAN_EXE="$<$<TARGET_EXISTS:roughscan>:$<TARGET_FILE:roughscan>>")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(core)
if(ROUGHSCAN_WITH_SIM OR ROUGHSCAN_WITH_HW)
  add_subdirectory(io)
endif()
if(ROUGHSCAN_WITH_SIM)
  add_subdirectory(sim)
endif()
if(ROUGHSCAN_WITH_HW)
  add_subdirectory(hw)
endif()
if(ROUGHSCAN_WITH_SIM)
  add_subdirectory(eval)
endif()
if(ROUGHSCAN_WITH_APP)
  add_subdirectory(app)
endif()
# Reliability (fuzz replays, bad-input catalogue, determinism, numerical guards).
if(ROUGHSCAN_WITH_APP)
  add_subdirectory(reliability)
endif()

# Docs as a manual (issue 20): every relative link and every section citation of a docs page in docs/,
# README.md and the code resolves inside the repository (scripts/check_doc_links.py), and the
# checker reports each kind of broken citation in a fixture built to fail.
add_test(NAME DocLinksTest.EveryCitationResolves
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_doc_links.py ${PROJECT_SOURCE_DIR})
add_test(NAME DocLinksTest.BrokenCitationsAreReported
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_doc_links.py
          ${PROJECT_SOURCE_DIR}/tests/docs/link_fixture)
set_tests_properties(DocLinksTest.BrokenCitationsAreReported PROPERTIES PASS_REGULAR_EXPRESSION
  "README[.]md:3: link 'missing[.]md': missing[.]md does not exist.*no heading '#nope'.*cites DESIGN[.]md, which is not in the repository.*app/x[.]cpp:1: 'docs/page[.]md §4': docs/page[.]md has no section 4.*6 unresolved citation")
