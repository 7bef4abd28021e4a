# Benchmarks: see bench_*.cpp
