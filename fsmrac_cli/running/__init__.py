"""Running a scenario: the checks before a run, the law's design, the run itself and its result."""
