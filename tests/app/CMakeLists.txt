# GoogleTest suites for app/ (one file per concept, suite named after it).
