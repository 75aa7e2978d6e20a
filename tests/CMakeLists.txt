find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(fringe_core_tests
  core/angular_spectrum_test.cc
  core/colour_test.cc
  core/czt_test.cc
  core/disk_area_test.cc
  core/fft_test.cc
  core/fraunhofer_test.cc
  core/fresnel_test.cc
  core/illumination_test.cc
  core/line_render_test.cc
  core/low_rank_test.cc
  core/phase_space_picture_test.cc
  core/profile_test.cc
  core/propagation_test.cc
  core/rayleigh_sommerfeld_test.cc
  core/ray_matrix_test.cc
  core/render_test.cc
  core/rays_test.cc
  core/sampling_test.cc
  core/separable_render_test.cc
  core/separable_wdf_test.cc
  core/special_functions_test.cc
  core/spectrum_test.cc
  core/status_test.cc
  core/transmittance_test.cc
  core/wdf_projection_test.cc
  core/wdf_test.cc
)
target_link_libraries(fringe_core_tests PRIVATE fringe::core GTest::gtest_main GTest::gmock fringe_warnings)
gtest_discover_tests(fringe_core_tests DISCOVERY_TIMEOUT 60)

add_executable(fringe_image_io_tests client/image_file_test.cc)
target_link_libraries(fringe_image_io_tests PRIVATE fringe::image_io GTest::gtest_main fringe_warnings)
gtest_discover_tests(fringe_image_io_tests DISCOVERY_TIMEOUT 60)

# The core must not depend on gRPC, protobuf or OpenImageIO: its sources may
# not include them, and a binary of the core alone may not load them.
add_test(NAME build.core_has_no_transport_or_image_deps
  COMMAND ${CMAKE_COMMAND} -DCORE_DIR=${PROJECT_SOURCE_DIR}/core
          -DBINARY=$<TARGET_FILE:fringe_core_tests>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build/check_core_deps.cmake)

# The demo runs end to end and writes its files.
add_test(NAME demo.core_demo_writes_outputs
  COMMAND ${CMAKE_COMMAND} -DDEMO=$<TARGET_FILE:fringe-demo> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/demo-out
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build/check_demo.cmake)

if(FRINGE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
