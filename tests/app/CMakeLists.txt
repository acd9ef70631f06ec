# GoogleTest suites for app/ (one file per concept, suite named after it).

# Sweeps: file parsing and run lists, sweep directories and merge, the process runner.
roughscan_add_test(sweep_test SOURCES sweep_test.cpp LIBS roughscan_sweep)
roughscan_add_test(sweep_store_test SOURCES sweep_store_test.cpp LIBS roughscan_sweep)
roughscan_add_test(sweep_runner_test SOURCES sweep_runner_test.cpp LIBS roughscan_sweep)

# analyze verb: profile CSV reading, JSON against the definition, error lines.
roughscan_add_test(analyze_test SOURCES analyze_test.cpp LIBS roughscan_measure_verbs)
