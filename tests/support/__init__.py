"""Test support shared by the tests, the benchmarks and the scripts (not shipped)."""
