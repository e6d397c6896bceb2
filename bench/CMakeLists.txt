# Benchmarks are not tests: run them by hand (docs/performance.md).
