# GoogleTest suites for hw/ (one file per concept, suite named after it).
