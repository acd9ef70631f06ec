include(GoogleTest)

# roughscan_add_test(NAME SOURCES ... LIBS ...): one GoogleTest binary, tests discovered
# at test time so a broken binary shows as a failing test, not a build break.
function(roughscan_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock roughscan_warnings)
  target_compile_definitions(${name} PRIVATE
    ROUGHSCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROUGHSCAN_BINARY_DIR="${PROJECT_BINARY_DIR}"
    ROUGHSCAN_EXE="$<$<TARGET_EXISTS:roughscan>:$<TARGET_FILE:roughscan>>")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(core)
if(ROUGHSCAN_WITH_SIM)
  add_subdirectory(sim)
endif()
if(ROUGHSCAN_WITH_HW)
  add_subdirectory(hw)
endif()
if(ROUGHSCAN_WITH_APP)
  add_subdirectory(app)
endif()
# Reliability (fuzz replays, bad-input catalogue, determinism, numerical guards).
if(ROUGHSCAN_WITH_APP)
  add_subdirectory(reliability)
endif()
