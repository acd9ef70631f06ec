# GoogleTest suites for sim/ (one file per concept, suite named after it).
