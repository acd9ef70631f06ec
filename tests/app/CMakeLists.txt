# GoogleTest suites for app/ (one file per concept, suite named after it).

# Sweeps: file parsing and run lists, sweep directories and merge, the process runner.
roughscan_add_test(sweep_test SOURCES sweep_test.cpp LIBS roughscan_sweep)
roughscan_add_test(sweep_store_test SOURCES sweep_store_test.cpp LIBS roughscan_sweep)
roughscan_add_test(sweep_runner_test SOURCES sweep_runner_test.cpp LIBS roughscan_sweep)
roughscan_add_test(sweep_verb_test SOURCES sweep_verb_test.cpp LIBS roughscan_sweep)

# analyze verb: profile CSV reading, JSON against the definition, error lines.
roughscan_add_test(analyze_test SOURCES analyze_test.cpp LIBS roughscan_measure_verbs)
roughscan_add_test(stripe_visibility_test SOURCES stripe_visibility_test.cpp LIBS roughscan_scenario)

# Scenarios, reports (roughscan_scenario: no simulator library needed).
roughscan_add_test(scenario_loader_test SOURCES scenario_loader_test.cpp LIBS roughscan_scenario)
roughscan_add_test(schema_test SOURCES schema_test.cpp LIBS roughscan_scenario)
roughscan_add_test(report_test SOURCES report_test.cpp LIBS roughscan_scenario)
roughscan_add_test(progress_test SOURCES progress_test.cpp LIBS roughscan_scenario)
# A run's warnings and its scenario's checks (app/run_health.hpp, app/run_checks.hpp).
roughscan_add_test(run_health_test SOURCES run_health_test.cpp LIBS roughscan_scenario)
roughscan_add_test(run_checks_test SOURCES run_checks_test.cpp LIBS roughscan_scenario)
# report.html and the terminal summary's tables (app/report_html.hpp, app/run_summary.hpp).
roughscan_add_test(report_html_test SOURCES report_html_test.cpp LIBS roughscan_scenario)
# The frame (title, legend, metre ticks, scale bar) of the navigation figures.
roughscan_add_test(figure_frame_test SOURCES figure_frame_test.cpp LIBS roughscan_app)
# The figure script started before a run's frames (app/runner.hpp, FigureProcess).
roughscan_add_test(figure_process_test SOURCES figure_process_test.cpp LIBS roughscan_app)
# How a guarded stream ends early (app/fault_guard.hpp) on a scripted sensor head.
roughscan_add_test(fault_guard_test SOURCES fault_guard_test.cpp LIBS roughscan_app)
# A simulator recording's kept truth (app/recorded_truth.hpp).
roughscan_add_test(recorded_truth_test SOURCES recorded_truth_test.cpp LIBS roughscan_app)
roughscan_add_test(layering_test SOURCES layering_test.cpp)
# The allowed core/ sub-library dependencies, from the table the configure check uses.
string(REPLACE ";" " " roughscan_core_allowed "${ROUGHSCAN_CORE_ALLOWED}")
target_compile_definitions(layering_test PRIVATE ROUGHSCAN_CORE_ALLOWED="${roughscan_core_allowed}")
# `roughscan run` through the executable: exit codes and error lines, report keys,
# determinism, --set/--seed, figures.
roughscan_add_test(run_verb_test SOURCES run_verb_test.cpp LIBS nlohmann_json::nlohmann_json)
# Command-line errors: did-you-mean for verbs and options (app/verbs.cpp, app/did_you_mean.hpp).
# The lean roughscan-analyze gives the same lines (app/cli_usage.hpp). The `roughscan`
# dispatcher (app/dispatch.hpp) against roughscan-full and against a stand-in for it that
# prints what it was started with (dispatch_stand_in.cpp).
add_executable(dispatch_stand_in dispatch_stand_in.cpp)
target_link_libraries(dispatch_stand_in PRIVATE roughscan_warnings)
roughscan_add_test(cli_test SOURCES cli_test.cpp LIBS roughscan_scenario)
add_dependencies(cli_test roughscan roughscan-full roughscan-analyze dispatch_stand_in)
target_compile_definitions(cli_test PRIVATE ROUGHSCAN_ANALYZE_EXE="$<TARGET_FILE:roughscan-analyze>"
  ROUGHSCAN_FULL_EXE="$<TARGET_FILE:roughscan-full>"
  DISPATCH_STAND_IN_EXE="$<TARGET_FILE:dispatch_stand_in>")
add_dependencies(run_verb_test roughscan)
# Issue 24 through the executable: more laser never measures worse in sun; one warning
# when the stripe cannot be seen.
roughscan_add_test(outdoor_exposure_test SOURCES outdoor_exposure_test.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(outdoor_exposure_test roughscan)

# The install tree: `cmake --install` to a temporary prefix, then an outside project
# (tests/consumer) finds the package, links roughscan::core, ::sim and ::hw, and runs.
add_test(NAME InstallTest.ConsumerFindsAndLinksThePackage
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(InstallTest.ConsumerFindsAndLinksThePackage PROPERTIES TIMEOUT 600)

# stripe verb: images on disk, sub-pixel columns, background subtraction, error lines.
roughscan_add_test(stripe_verb_test SOURCES stripe_verb_test.cpp LIBS roughscan_measure_verbs opencv_imgcodecs opencv_imgproc opencv_videoio)

# The paper's experiments inside a run: classification scoring, survey, edges (issue 5).
roughscan_add_test(experiments_test SOURCES experiments_test.cpp LIBS roughscan_app)
# The truth-based path scores and stop rules of a navigation run (app::PathScorer).
roughscan_add_test(navigation_scoring_test SOURCES navigation_scoring_test.cpp LIBS roughscan_app)

# `roughscan render` through the executable: frames, depth and labels against the head's
# geometry and the terrain, stripe truth, poses, determinism, bad input.
roughscan_add_test(render_verb_test SOURCES render_verb_test.cpp
  LIBS nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO)
add_dependencies(render_verb_test roughscan)

# report.html in Debian's headless Chromium (issue 20): every image loaded, the screenshot
# not blank, the figures on screen, the text a reader needs (name, settings, verdicts, signed
# errors, links), and the --no-figures page; skipped (77) when chromium is missing or cannot
# start.
add_test(NAME ReportBrowserTest.ReportHtmlRendersWithItsFigures
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/app/report_browser_test.py
          $<TARGET_FILE:roughscan> ${PROJECT_SOURCE_DIR})
set_tests_properties(ReportBrowserTest.ReportHtmlRendersWithItsFigures PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 300)

# `roughscan templates build` over a two-condition plan through the executable (issue 22).
roughscan_add_test(templates_verb_test SOURCES templates_verb_test.cpp LIBS roughscan_core_classify)
add_dependencies(templates_verb_test roughscan)
