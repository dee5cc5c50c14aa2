# Benchmarks (not run by ctest): time the pipeline on ../shared/data (see tests/bench/README.md).
