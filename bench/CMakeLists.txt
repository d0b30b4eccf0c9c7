# Benchmarks (Google Benchmark) and evaluation programs. Not run by CTest.
