"""Checks of a built ruleset a schema cannot make: numbers, defuzzifiers, duplicates and
contradictions, coverage gaps and no-fire regions (:mod:`.passes` runs them in order)."""
