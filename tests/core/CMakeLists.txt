# GoogleTest suites for core/ (one file per concept, suite named after it).
