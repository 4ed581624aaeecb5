"""Benchmark and reproduction scripts (run them as scripts; the tests import some of their functions)."""
