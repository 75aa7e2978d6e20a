# libFuzzer targets (FRINGE_FUZZ=ON with clang; deploy/fuzz.sh runs them).
add_executable(fringe_scene_fuzz scene_fuzz.cc)
target_include_directories(fringe_scene_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/server)
target_link_libraries(fringe_scene_fuzz PRIVATE fringe_service)
target_link_options(fringe_scene_fuzz PRIVATE -fsanitize=fuzzer)
