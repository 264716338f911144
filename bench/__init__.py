"""Benchmarks (``make bench``): measurements, never tests.  See docs/building.md."""
