find_package(GTest REQUIRED)
find_package(ZLIB REQUIRED)
include(GoogleTest)

add_executable(fringe_core_tests
  core/angular_spectrum_test.cc
  core/auto_sampling_test.cc
  core/colour_test.cc
  core/czt_test.cc
  core/disk_area_test.cc
  core/fft_effort_for_tests.cc
  core/fft_test.cc
  core/fraunhofer_test.cc
  core/fresnel_test.cc
  core/paraxial_error_test.cc
  core/periodic_test.cc
  core/illumination_test.cc
  core/light_band_test.cc
  core/line_render_test.cc
  core/regime_test.cc
  core/plan_test.cc
  core/battery_test.cc
  core/estimate_checks_test.cc
  core/render_ladder_test.cc
  core/low_rank_test.cc
  core/phase_space_picture_test.cc
  core/profile_test.cc
  core/propagation_test.cc
  core/rayleigh_sommerfeld_test.cc
  core/ray_matrix_test.cc
  core/render_test.cc
  core/rays_test.cc
  core/rays_4d_test.cc
  core/scene_rays_test.cc
  core/sampling_test.cc
  core/separable_render_test.cc
  core/separable_wdf_test.cc
  core/special_functions_test.cc
  core/spectrum_test.cc
  core/stability_test.cc
  core/sweep_test.cc
  core/status_test.cc
  core/transmittance_test.cc
  core/wdf_projection_test.cc
  core/wdf_slice_test.cc
  core/recent_cache_test.cc
  core/scratch_pool_test.cc
  core/scene_wdf4d_test.cc
  core/wdf_transport_test.cc
  core/wdf_test.cc
)
target_link_libraries(fringe_core_tests PRIVATE fringe::core GTest::gtest_main GTest::gmock fringe_warnings)
gtest_discover_tests(fringe_core_tests DISCOVERY_TIMEOUT 60)

add_executable(fringe_image_io_tests client/image_file_test.cc client/output_path_test.cc)
target_include_directories(fringe_image_io_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/server)
target_link_libraries(fringe_image_io_tests PRIVATE fringe::image_io ZLIB::ZLIB GTest::gtest_main fringe_warnings)
gtest_discover_tests(fringe_image_io_tests DISCOVERY_TIMEOUT 60)

# The core must not depend on gRPC, protobuf or OpenImageIO: its sources may
# not include them, and a binary of the core alone may not load them.
add_test(NAME build.core_has_no_transport_or_image_deps
  COMMAND ${CMAKE_COMMAND} -DCORE_DIR=${PROJECT_SOURCE_DIR}/core
          -DBINARY=$<TARGET_FILE:fringe_core_tests>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build/check_core_deps.cmake)

# The thin CLI loads no image library (issue 21), and where it is linked
# statically no shared gRPC either.
if(FRINGE_STATIC_CLI)
  set(cli_max_libs 16)
else()
  set(cli_max_libs 80)
endif()
add_test(NAME build.cli_loads_no_image_library
  COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:fringe> -DMAX_LIBS=${cli_max_libs}
          -DSTATIC=${FRINGE_STATIC_CLI} -P ${CMAKE_CURRENT_SOURCE_DIR}/build/check_cli_deps.cmake)

# The demo runs end to end and writes its files.
add_test(NAME demo.core_demo_writes_outputs
  COMMAND ${CMAKE_COMMAND} -DDEMO=$<TARGET_FILE:fringe-demo> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/demo-out
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build/check_demo.cmake)

if(FRINGE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The gRPC service, in-process on an ephemeral loopback port.
add_executable(fringe_service_tests server/service_test.cc server/disk_tier_test.cc
                                    server/peer_socket_test.cc proto/json_test.cc
                                    core/fft_effort_for_tests.cc)
target_include_directories(fringe_service_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/server)
target_link_libraries(fringe_service_tests PRIVATE fringe_service ZLIB::ZLIB GTest::gtest_main fringe_warnings)
gtest_discover_tests(fringe_service_tests DISCOVERY_TIMEOUT 60)

# The HTTP/JSON gateway beside the gRPC service over one core.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB_CLIENT REQUIRED IMPORTED_TARGET cpp-httplib)
add_executable(fringe_http_tests server/http_gateway_test.cc core/fft_effort_for_tests.cc)
target_include_directories(fringe_http_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/server)
target_link_libraries(fringe_http_tests PRIVATE fringe_service PkgConfig::HTTPLIB_CLIENT ZLIB::ZLIB
                      GTest::gtest_main fringe_warnings)
target_compile_definitions(fringe_http_tests PRIVATE
  FRINGE_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
gtest_discover_tests(fringe_http_tests DISCOVERY_TIMEOUT 60)

# The image-mask cases as PNG files and scenes, for the CLI's end-to-end test.
add_executable(fringe_mask_fixtures server/mask_fixtures.cc)
target_include_directories(fringe_mask_fixtures PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/server)
target_link_libraries(fringe_mask_fixtures PRIVATE fringe::proto ZLIB::ZLIB fringe_warnings)

add_test(NAME server.cli_end_to_end
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server/cli_test.sh ${CMAKE_BINARY_DIR}/bin
          ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(server.cli_end_to_end PROPERTIES TIMEOUT 300)
target_compile_definitions(fringe_service_tests PRIVATE
  FRINGE_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# The dashboard in Debian's chromium, driven by playwright-core (installed
# by deploy/install-deps.sh into tests/web/node_modules); screenshots go to
# build/test-artifacts/web.
find_program(NODE_EXECUTABLE node)
if(NOT NODE_EXECUTABLE)
  set(NODE_EXECUTABLE node)  # the test then fails, saying so: run deploy/install-deps.sh
endif()
add_test(NAME web.dashboard_in_chromium
  COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/web/dashboard_test.mjs
          --bin ${CMAKE_BINARY_DIR}/bin --examples ${PROJECT_SOURCE_DIR}/examples
          --out ${CMAKE_BINARY_DIR}/test-artifacts/web)
set_tests_properties(web.dashboard_in_chromium PROPERTIES TIMEOUT 300)

# Access control (tokens, TLS, the listen rule) and replicas.
add_executable(fringe_access_tests server/access_test.cc core/fft_effort_for_tests.cc)
target_include_directories(fringe_access_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/server)
target_link_libraries(fringe_access_tests PRIVATE fringe_service fringe::channel
                      PkgConfig::HTTPLIB_CLIENT GTest::gtest_main fringe_warnings)
gtest_discover_tests(fringe_access_tests DISCOVERY_TIMEOUT 60)

# The redis tier against a real redis-server on a loopback port.
pkg_check_modules(HIREDIS_CLIENT REQUIRED IMPORTED_TARGET hiredis)
add_executable(fringe_redis_tests server/redis_test.cc core/fft_effort_for_tests.cc)
target_include_directories(fringe_redis_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/server)
target_link_libraries(fringe_redis_tests PRIVATE fringe_service PkgConfig::HIREDIS_CLIENT
                      PkgConfig::HTTPLIB_CLIENT GTest::gtest_main fringe_warnings)
gtest_discover_tests(fringe_redis_tests DISCOVERY_TIMEOUT 60)

# Two server processes sharing one redis-server, through the CLI.
add_test(NAME server.replicas_share_redis
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server/replicas_test.sh ${CMAKE_BINARY_DIR}/bin
          ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(server.replicas_share_redis PROPERTIES TIMEOUT 300)

# The deployment files offline: kustomize render, systemd verify, Containerfile.
add_test(NAME deploy.manifests_render_and_hold
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/deploy/deploy_test.py ${PROJECT_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(deploy.manifests_render_and_hold PROPERTIES TIMEOUT 120)

# Load and faults on a real server: fringe bench, stalled and vanishing
# clients, SIGKILL while caching, a full disk, an unusable cache dir.
add_test(NAME server.load_and_faults
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server/load_test.sh ${CMAKE_BINARY_DIR}/bin
          ${PROJECT_SOURCE_DIR}/examples ${FRINGE_PYTHON_DIR})
set_tests_properties(server.load_and_faults PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)

# The Python client's own tests (Debian's python3-pytest) against real
# servers, and examples/python/ run headless (their PNGs in test-artifacts).
add_test(NAME python.client
  COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/client/python/tests)
set_tests_properties(python.client PROPERTIES TIMEOUT 600
  ENVIRONMENT "PYTHONPATH=${FRINGE_PYTHON_DIR};FRINGE_BIN=${CMAKE_BINARY_DIR}/bin;FRINGE_EXAMPLES=${PROJECT_SOURCE_DIR}/examples;FRINGE_ARTIFACTS=${CMAKE_BINARY_DIR}/test-artifacts/python")
