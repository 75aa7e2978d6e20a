find_package(benchmark REQUIRED)
pkg_check_modules(FFTW3_BENCH REQUIRED IMPORTED_TARGET fftw3)

# WDF vs the bare FFTW work it needs; prints the ratio per N.
add_executable(fringe-bench-wdf wdf_bench.cc)
target_link_libraries(fringe-bench-wdf PRIVATE fringe::core benchmark::benchmark PkgConfig::FFTW3_BENCH fringe_warnings)

# Smoke test: the benchmark runs and prints its ratio table (no timing asserted).
add_test(NAME bench.wdf_prints_ratios
  COMMAND fringe-bench-wdf --benchmark_filter=/1024 --benchmark_min_time=0.01)
set_tests_properties(bench.wdf_prints_ratios PROPERTIES PASS_REGULAR_EXPRESSION "WDF/FFT")
