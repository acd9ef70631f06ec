# GoogleTest suites for eval/ (one file per concept, suite named after it).
roughscan_add_test(scoring_test SOURCES scoring_test.cpp LIBS roughscan_eval_scores)
roughscan_add_test(truth_scorer_test SOURCES truth_scorer_test.cpp LIBS roughscan_eval OpenImageIO::OpenImageIO)
