find_package(benchmark REQUIRED)
pkg_check_modules(FFTW3_BENCH REQUIRED IMPORTED_TARGET fftw3)

# WDF vs the bare FFTW work it needs; prints the ratio per N.
add_executable(fringe-bench-wdf wdf_bench.cc)
target_link_libraries(fringe-bench-wdf PRIVATE fringe::core benchmark::benchmark PkgConfig::FFTW3_BENCH fringe_warnings)
