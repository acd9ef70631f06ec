# The Python module `roughscan` (docs/python.md): pybind11 bindings over the C++ entry points
# (the analyze verb's core, core::ExtractStripe, the scenario loader, sim::Simulator,
# core::RoughnessPipeline, the run verb's runner). Built as the package folder
# ${PROJECT_BINARY_DIR}/python/roughscan (so PYTHONPATH=build/python imports it) and installed
# into the Python site directory under the prefix (component `python`).

# The extension module: roughscan/_core.<abi>.so beside the package's Python files.
pybind11_add_module(roughscan_python MODULE NO_EXTRAS
  module.cpp
  bind_analyze.cpp
  bind_scenario.cpp
  bind_sim.cpp
  bind_pipeline.cpp
)
target_link_libraries(roughscan_python PRIVATE roughscan_app roughscan_warnings)
target_include_directories(roughscan_python PRIVATE ${PROJECT_SOURCE_DIR})
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/roughscan)
set_target_properties(roughscan_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${package_dir})

# The package's pure-Python files and type stubs, copied beside the module at build time.
set(package_files __init__.py __init__.pyi py.typed)
foreach(f ${package_files})
  add_custom_command(OUTPUT ${package_dir}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/roughscan/${f} ${package_dir}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/roughscan/${f})
  list(APPEND package_outputs ${package_dir}/${f})
endforeach()
add_custom_target(roughscan_python_files ALL DEPENDS ${package_outputs})
add_dependencies(roughscan_python roughscan_python_files)

# Installed into <prefix>/${ROUGHSCAN_PYTHON_INSTALL_DIR}/roughscan.
install(TARGETS roughscan_python LIBRARY DESTINATION ${ROUGHSCAN_PYTHON_INSTALL_DIR}/roughscan
  COMPONENT python)
list(TRANSFORM package_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/roughscan/)
install(FILES ${package_files} DESTINATION ${ROUGHSCAN_PYTHON_INSTALL_DIR}/roughscan
  COMPONENT python)

# The pytest suite (tests/python) under ctest, with Debian's interpreter and its pytest.
if(ROUGHSCAN_BUILD_TESTS)
  add_test(NAME python_pytest
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}
      ROUGHSCAN_EXE=$<TARGET_FILE:roughscan> ROUGHSCAN_BUILD_DIR=${PROJECT_BINARY_DIR}
      ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_pytest PROPERTIES TIMEOUT 300 LABELS python)
  # The three examples (examples/python), small and non-interactive (matplotlib's Agg),
  # each writing into its own folder of the build tree.
  set(example_args_profile_roughness --out roughness.png)
  set(example_args_gravel_extractors --frames 4 --terrain-size-m 0.8,0.5)
  set(example_args_parameter_study --frames 3 --powers-mw 0.5,2 --extractions max
    --terrain-size-m 0.8,0.5 --out study.csv)
  foreach(example profile_roughness gravel_extractors parameter_study)
    set(dir ${CMAKE_CURRENT_BINARY_DIR}/examples/${example})
    file(MAKE_DIRECTORY ${dir})
    add_test(NAME python_example_${example}
      COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR} MPLBACKEND=Agg
        ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/${example}.py
        ${example_args_${example}}
      WORKING_DIRECTORY ${dir})
    set_tests_properties(python_example_${example} PROPERTIES TIMEOUT 120 LABELS python)
  endforeach()
endif()
# The module against numpy and the C++ pipeline benchmark (bench/python_benchmark.py):
# under ctest only a small case, which checks the two agree and keeps it alive.
if(ROUGHSCAN_BUILD_BENCHMARKS)
  add_test(NAME python_benchmark_dry_run
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}
      ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/python_benchmark.py --dry-run
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_benchmark_dry_run PROPERTIES TIMEOUT 120 LABELS bench)
endif()
