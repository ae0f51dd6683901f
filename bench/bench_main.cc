// Google Benchmark's main for aplnav_bench.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
