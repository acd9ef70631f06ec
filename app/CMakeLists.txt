# The `roughscan` command line: parses, wires a backend to the core, writes reports.
# roughscan_sweep: sweep files, run lists, the process runner and sweep directories
# (app/sweep*.hpp); no simulator dependency, so its tests build fast.
add_library(roughscan_sweep STATIC
  sweep.cpp
  sweep_runner.cpp
  sweep_store.cpp
)
target_include_directories(roughscan_sweep PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roughscan_sweep
  PUBLIC yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE roughscan_warnings)

# roughscan_cli: the command line's one-line usage errors with did-you-mean
# (app/cli_usage.hpp, app/did_you_mean.hpp), on CLI11 alone; `roughscan` and
# `roughscan-analyze` both link it, and the scenario loader's did-you-mean is the same.
add_library(roughscan_cli STATIC cli_usage.cpp did_you_mean.cpp)
target_include_directories(roughscan_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roughscan_cli PUBLIC CLI11::CLI11 PRIVATE roughscan_warnings)

# roughscan_analyze_verb: `analyze` alone, on the profile numerics of core/measure only
# (roughscan_core_measure_profile: the C++ standard library alone; no OpenCV, simulator or
# image I/O), so that the lean `roughscan-analyze` below loads no library but the C++
# runtime (docs/roughness.md, "analyze on long profiles").
add_library(roughscan_analyze_verb STATIC verb_analyze.cpp)
target_include_directories(roughscan_analyze_verb PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roughscan_analyze_verb
  PUBLIC roughscan_core_measure_profile nlohmann_json::nlohmann_json CLI11::CLI11
  PRIVATE roughscan_warnings)
# Its profile parameters and scaling exponent as JSON (issue 20), shared with report.json.
target_sources(roughscan_analyze_verb PRIVATE profile_parameters_json.cpp)

# roughscan_dispatch: what the two lean executables share (app/dispatch.hpp): `analyze` run
# as `roughscan analyze`, its faults as one line, and the exec of the full program.
add_library(roughscan_dispatch STATIC dispatch.cpp)
target_include_directories(roughscan_dispatch PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roughscan_dispatch
  PUBLIC roughscan_analyze_verb roughscan_cli PRIVATE roughscan_warnings)
# The installed full program relative to the installed `roughscan` (GNUInstallDirs:
# PREFIX/bin -> PREFIX/libexec). libexec is one level below the prefix, as bin is, so what the
# full program finds from its own path (PREFIX/share/roughscan/scripts, the image module under
# PREFIX/lib*/roughscan: app/runner.cpp, io/media.cpp) is found from either folder.
file(RELATIVE_PATH roughscan_full_from_bindir ${CMAKE_INSTALL_FULL_BINDIR}
  ${CMAKE_INSTALL_FULL_LIBEXECDIR}/roughscan-full)
target_compile_definitions(roughscan_dispatch PRIVATE ROUGHSCAN_VERSION="${PROJECT_VERSION}"
  ROUGHSCAN_FULL_FROM_BINDIR="${roughscan_full_from_bindir}")

# roughscan_link_static(TARGET): linked statically (the C library and the C++ runtime too:
# Debian's libc6-dev and libstdc++-dev ship the archives), so that it starts without the
# dynamic loader: about 2 ms less CPU per call (docs/roughness.md, "analyze on long profiles").
# Not under the sanitizers, whose runtimes are shared, nor where a static C++ program does not
# link.
function(roughscan_link_static target)
  if(ROUGHSCAN_SANITIZE OR ROUGHSCAN_FUZZ)
    return()
  endif()
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_LINK_OPTIONS -static)
  check_cxx_source_compiles("#include <string>\n#include <thread>\nint main(int c, char**) { std::thread t([]{}); t.join(); return static_cast<int>(std::to_string(c).size()); }"
    ROUGHSCAN_STATIC_CXX_LINKS)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  if(ROUGHSCAN_STATIC_CXX_LINKS)
    target_link_options(${target} PRIVATE -static)
  endif()
endfunction()

# roughscan-analyze: the same verb as `roughscan analyze`, as its own small executable.
add_executable(roughscan-analyze analyze_main.cpp)
target_link_libraries(roughscan-analyze PRIVATE roughscan_dispatch roughscan_warnings)
roughscan_link_static(roughscan-analyze)
install(TARGETS roughscan-analyze RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# roughscan_measure_verbs: `analyze` and `stripe`, the verbs that apply the core to a
# user's own profile or image; core only (no simulator), so their tests build fast.
add_library(roughscan_measure_verbs STATIC
  verb_stripe.cpp
)
target_include_directories(roughscan_measure_verbs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roughscan_measure_verbs
  PUBLIC roughscan_core roughscan_analyze_verb nlohmann_json::nlohmann_json CLI11::CLI11
  PRIVATE roughscan_io roughscan_warnings)

# roughscan_scenario: scenarios (YAML loader, --set, schema), reports and progress. The
# reports hold eval/'s run scores (roughscan_eval_scores: no simulator library).
add_library(roughscan_scenario STATIC
  scenario.cpp
  scenario_layout.cpp
  scenario_loader.cpp
  schema.cpp
  report.cpp
  progress.cpp
  stripe_visibility.cpp
  run_health.cpp
  run_checks.cpp
  run_summary.cpp
  report_html.cpp
  report_sections.cpp
  text_format.cpp
)
target_include_directories(roughscan_scenario PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roughscan_scenario
  PUBLIC roughscan_core roughscan_cli roughscan_eval_scores roughscan_sweep roughscan_sim_layout yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE roughscan_warnings)
# The `hardware:` section (hw/config.hpp) validates through roughscan_hw_config (the
# section's checks only, no device code).
target_link_libraries(roughscan_scenario PUBLIC roughscan_hw_config)
target_compile_definitions(roughscan_scenario PUBLIC ROUGHSCAN_VERSION="${PROJECT_VERSION}")

# roughscan_app holds everything but main() so tests can call the verbs in-process.
add_library(roughscan_app STATIC
  verbs.cpp
  backend.cpp
  runner.cpp
  fault_guard.cpp
  run_timing.cpp
  verb_run.cpp
  verb_schema.cpp
)
target_include_directories(roughscan_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roughscan_app
  PUBLIC roughscan_scenario roughscan_eval roughscan_core roughscan_measure_verbs roughscan_sim roughscan_hw yaml-cpp nlohmann_json::nlohmann_json CLI11::CLI11
  PRIVATE roughscan_warnings TBB::tbb opencv_core)
target_compile_definitions(roughscan_app PUBLIC ROUGHSCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The hardware verbs: hw, record, calibrate (app/verb_hw.cpp, verb_record.cpp, verb_calibrate.cpp).
target_sources(roughscan_app PRIVATE verb_hw.cpp verb_record.cpp verb_calibrate.cpp recorded_truth.cpp
  profile_report.cpp stripe_frame.cpp)
target_link_libraries(roughscan_app PRIVATE roughscan_io)

# The sweep verb (app/verb_sweep.cpp) on roughscan_sweep.
target_sources(roughscan_app PRIVATE verb_sweep.cpp)
target_link_libraries(roughscan_app PUBLIC roughscan_sweep)

# The navigation loop (app/navigation_run.cpp, issue 6); the graph-segmentation baseline
# (OpenCV contrib ximgproc, in io/media.hpp's module) stays out of roughscan_core.
target_sources(roughscan_app PRIVATE navigation_degradation.cpp navigation_run.cpp navigation_scoring.cpp
  figure_frame.cpp)
target_link_libraries(roughscan_app PRIVATE roughscan_io)

# The paper's experiments and surface classes (issue 5): per-frame classification, survey,
# edges, stages (app/experiments.cpp) and `roughscan templates build` (verb_templates.cpp).
target_sources(roughscan_app PRIVATE experiments.cpp verb_templates.cpp template_build.cpp)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/experiment_figures.py
  DESTINATION ${CMAKE_INSTALL_DATADIR}/roughscan/scripts)

# The render verb (app/verb_render.cpp): frames and ground-truth maps (written by
# hw/image_io through OpenImageIO).
target_sources(roughscan_app PRIVATE verb_render.cpp)
target_link_libraries(roughscan_app PRIVATE opencv_imgproc)

# roughscan-full: the whole command line (app/full_main.cpp), every verb with the simulator,
# the hardware verbs and their shared libraries; installed under libexec, since users run it
# through `roughscan`.
add_executable(roughscan-full full_main.cpp)
target_link_libraries(roughscan-full PRIVATE roughscan_app roughscan_warnings)
install(TARGETS roughscan-full RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR})

# roughscan: the command line as users type it, a dispatcher (app/main.cpp, app/dispatch.hpp)
# that runs `analyze` in process (lean, static like roughscan-analyze) and execs roughscan-full
# for everything else; building it builds roughscan-full, so that it always works.
add_executable(roughscan main.cpp)
target_link_libraries(roughscan PRIVATE roughscan_dispatch roughscan_warnings)
roughscan_link_static(roughscan)
add_dependencies(roughscan roughscan-full)
install(TARGETS roughscan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/figures.py
  DESTINATION ${CMAKE_INSTALL_DATADIR}/roughscan/scripts)
