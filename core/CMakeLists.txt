# fringe::core — the physics library. Plain C++20: FFTW and Eigen only, no
# gRPC, protobuf or image library (checked below and by tests/build).
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
# libfftw3_threads ships with libfftw3-dev but is not in fftw3.pc.
find_library(FFTW3_THREADS_LIB fftw3_threads REQUIRED)

add_library(fringe_core STATIC
  fringe/base/aligned.cc
  fringe/base/scratch_pool.cc
  fringe/scene/cie_tables.cc
  fringe/wave/angular_spectrum.cc
  fringe/wave/closed_forms.cc
  fringe/scene/colour.cc
  fringe/wave/czt.cc
  fringe/scene/disk_area.cc
  fringe/wave/fft.cc
  fringe/wave/field.cc
  fringe/wave/fraunhofer.cc
  fringe/planning/auto_sampling.cc
  fringe/planning/decision_tape.cc
  fringe/scene/cell_average.cc
  fringe/wave/fresnel.cc
  fringe/planning/paraxial_error.cc
  fringe/scene/illumination.cc
  fringe/planning/light_band.cc
  fringe/render/line_render.cc
  fringe/scene/low_rank.cc
  fringe/phase_space/phase_space.cc
  fringe/phase_space/phase_space_picture.cc
  fringe/scene/profile.cc
  fringe/wave/propagation.cc
  fringe/wave/rayleigh_sommerfeld.cc
  fringe/wave/ray_matrix.cc
  fringe/planning/plan.cc
  fringe/planning/regime.cc
  fringe/render/render.cc
  fringe/phase_space/scene_wdf.cc
  fringe/wave/periodic.cc
  fringe/phase_space/rays.cc
  fringe/phase_space/rays_4d.cc
  fringe/planning/sampling.cc
  fringe/render/separable_render.cc
  fringe/render/sweep.cc
  fringe/phase_space/separable_wdf.cc
  fringe/wave/special_functions.cc
  fringe/scene/spectrum.cc
  fringe/base/status.cc
  fringe/scene/transmittance.cc
  fringe/phase_space/wdf.cc
  fringe/phase_space/wdf_projection.cc
  fringe/phase_space/wdf_slice.cc
  fringe/phase_space/wdf_transport.cc
  fringe/phase_space/wdf_store.cc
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
