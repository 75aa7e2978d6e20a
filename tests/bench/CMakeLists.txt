find_package(benchmark REQUIRED)
pkg_check_modules(FFTW3_BENCH REQUIRED IMPORTED_TARGET fftw3)

# WDF vs the bare FFTW work it needs; prints the ratio per N.
add_executable(fringe-bench-wdf wdf_bench.cc)
target_link_libraries(fringe-bench-wdf PRIVATE fringe::core benchmark::benchmark PkgConfig::FFTW3_BENCH fringe_warnings)

# FRESNEL and ANGULAR_SPECTRUM vs bare FFTW pairs of their windows.
find_library(FFTW3_THREADS_BENCH fftw3_threads REQUIRED)
add_executable(fringe-bench-propagation propagation_bench.cc)
target_link_libraries(fringe-bench-propagation PRIVATE fringe::core benchmark::benchmark
                      ${FFTW3_THREADS_BENCH} PkgConfig::FFTW3_BENCH fringe_warnings)

# The WDF render (1D grating, 30 wavelengths) vs a memory stream of its data.
add_executable(fringe-bench-wdf-render wdf_render_bench.cc)
target_link_libraries(fringe-bench-wdf-render PRIVATE fringe::core benchmark::benchmark fringe_warnings)

# Smoke test: the benchmark runs and prints its ratio table (no timing asserted).
add_test(NAME bench.wdf_prints_ratios
  COMMAND fringe-bench-wdf --benchmark_filter=/1024 --benchmark_min_time=0.01 --benchmark_repetitions=1)
set_tests_properties(bench.wdf_prints_ratios PROPERTIES PASS_REGULAR_EXPRESSION "WDF/FFT")
add_test(NAME bench.propagation_prints_ratios
  COMMAND fringe-bench-propagation "--benchmark_filter=/1024|BarePair/(2048|2560)x" --benchmark_min_time=0.01
          --benchmark_repetitions=1)
set_tests_properties(bench.propagation_prints_ratios PROPERTIES PASS_REGULAR_EXPRESSION "ANGULAR_SPECTRUM +1024")
add_test(NAME bench.wdf_render_prints_ratios
  COMMAND fringe-bench-wdf-render "--benchmark_filter=/1024/30/0" --benchmark_min_time=0.01
          --benchmark_repetitions=1)
set_tests_properties(bench.wdf_render_prints_ratios PROPERTIES PASS_REGULAR_EXPRESSION "1024 +30 +own")

# A 256-plane sweep of a 2048-pixel line vs one render of a plane (issue 19).
add_executable(fringe-bench-sweep sweep_bench.cc)
target_link_libraries(fringe-bench-sweep PRIVATE fringe::core benchmark::benchmark fringe_warnings)
add_test(NAME bench.sweep_prints_ratios
  COMMAND fringe-bench-sweep --benchmark_min_time=0.01 --benchmark_repetitions=1)
set_tests_properties(bench.sweep_prints_ratios PROPERTIES PASS_REGULAR_EXPRESSION "1 mm +256")

# The service: cold vs cached WDF render, and gRPC vs in-process for 512x512 floats.
add_executable(fringe-bench-service service_bench.cc)
target_include_directories(fringe-bench-service PRIVATE ${PROJECT_SOURCE_DIR}/tests/server)
target_link_libraries(fringe-bench-service PRIVATE fringe_service benchmark::benchmark fringe_warnings)
add_test(NAME bench.service_prints_ratios
  COMMAND fringe-bench-service --benchmark_min_time=0.01 --benchmark_repetitions=1)
set_tests_properties(bench.service_prints_ratios PROPERTIES PASS_REGULAR_EXPRESSION "cache: cold / cached")

# Speed against accuracy: every method and sampling on scenes across regimes -> CSV.
add_executable(fringe-bench-accuracy accuracy_bench.cc)
target_link_libraries(fringe-bench-accuracy PRIVATE fringe::core fringe_warnings)
add_test(NAME bench.accuracy_writes_csv
  COMMAND fringe-bench-accuracy --quick --repeats 1 --out ${CMAKE_CURRENT_BINARY_DIR}/accuracy-quick.csv)
set_tests_properties(bench.accuracy_writes_csv PROPERTIES PASS_REGULAR_EXPRESSION "slit N=1.*AUTO")
set_tests_properties(bench.accuracy_writes_csv PROPERTIES FIXTURES_SETUP accuracy_csv)
# Numerical robustness: every bench scene by every method renders finite values or refuses clearly.
add_test(NAME bench.every_scene_renders_finite COMMAND fringe-bench-accuracy --finite)
set_tests_properties(bench.every_scene_renders_finite PROPERTIES TIMEOUT 600)
add_test(NAME bench.accuracy_report_renders
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/accuracy_report.py
          ${CMAKE_CURRENT_BINARY_DIR}/accuracy-quick.csv ${CMAKE_CURRENT_BINARY_DIR}/accuracy-quick)
# The quick slice's AUTO must meet the tolerance on every scene.
set_tests_properties(bench.accuracy_report_renders PROPERTIES FIXTURES_REQUIRED accuracy_csv
                     PASS_REGULAR_EXPRESSION "AUTO above the tolerance: none")

# The dry run's plan against the render: predicted against measured time,
# planned against rendered method, estimate against budget (no timing asserted).
add_executable(fringe-bench-plan plan_bench.cc)
target_link_libraries(fringe-bench-plan PRIVATE fringe_service fringe_warnings)
add_test(NAME bench.plan_prints_spread
  COMMAND fringe-bench-plan --quick --examples ${PROJECT_SOURCE_DIR}/examples --only slit)
set_tests_properties(bench.plan_prints_spread PROPERTIES PASS_REGULAR_EXPRESSION "predicted time within 3x")

# Issue 21's round trip (whole processes: the CLI, a server, a numpy
# Fresnel), small and once: that it runs and prints its ratios.
add_test(NAME bench.roundtrip_prints_ratios
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/bench/roundtrip_bench.py
          --bin ${CMAKE_BINARY_DIR}/bin --runs 1 --pixels 256)
set_tests_properties(bench.roundtrip_prints_ratios PROPERTIES
  ENVIRONMENT "PYTHONPATH=${FRINGE_PYTHON_DIR}" TIMEOUT 300
  PASS_REGULAR_EXPRESSION "faster than numpy Fresnel through the CLI")
