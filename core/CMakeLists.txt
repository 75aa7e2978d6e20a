# fringe::core — the physics library. Plain C++20: FFTW and Eigen only, no
# gRPC, protobuf or image library (checked below and by tests/build).
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
# libfftw3_threads ships with libfftw3-dev but is not in fftw3.pc.
find_library(FFTW3_THREADS_LIB fftw3_threads REQUIRED)

add_library(fringe_core STATIC
  fringe/aligned.cc
  fringe/cie_tables.cc
  fringe/angular_spectrum.cc
  fringe/closed_forms.cc
  fringe/colour.cc
  fringe/czt.cc
  fringe/disk_area.cc
  fringe/fft.cc
  fringe/field.cc
  fringe/fraunhofer.cc
  fringe/auto_sampling.cc
  fringe/cell_average.cc
  fringe/fresnel.cc
  fringe/paraxial_error.cc
  fringe/illumination.cc
  fringe/light_band.cc
  fringe/line_render.cc
  fringe/low_rank.cc
  fringe/phase_space.cc
  fringe/phase_space_picture.cc
  fringe/profile.cc
  fringe/propagation.cc
  fringe/rayleigh_sommerfeld.cc
  fringe/ray_matrix.cc
  fringe/plan.cc
  fringe/regime.cc
  fringe/render.cc
  fringe/scene_wdf.cc
  fringe/periodic.cc
  fringe/rays.cc
  fringe/rays_4d.cc
  fringe/sampling.cc
  fringe/separable_render.cc
  fringe/separable_wdf.cc
  fringe/special_functions.cc
  fringe/spectrum.cc
  fringe/status.cc
  fringe/transmittance.cc
  fringe/wdf.cc
  fringe/wdf_projection.cc
  fringe/wdf_slice.cc
  fringe/wdf_transport.cc
  fringe/wdf_store.cc
)
add_library(fringe::core ALIAS fringe_core)
target_include_directories(fringe_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fringe_core
  PUBLIC Threads::Threads
  PRIVATE ${FFTW3_THREADS_LIB} PkgConfig::FFTW3 Eigen3::Eigen fringe_warnings)
set_target_properties(fringe_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Configure-time proof that nothing transport- or image-related reached the core.
get_target_property(_core_links fringe_core LINK_LIBRARIES)
foreach(_lib IN LISTS _core_links)
  if(_lib MATCHES "grpc|protobuf|OpenImageIO|OIIO")
    message(FATAL_ERROR "fringe::core must not link ${_lib}")
  endif()
endforeach()
