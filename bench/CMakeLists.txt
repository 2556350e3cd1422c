# Google Benchmark microbenchmarks (added with the fast engine).
