# fringe-server: the gRPC service (issue 5 fills it in). It already builds
# against Debian's gRPC and protobuf so packaging problems surface early.
find_package(CLI11 CONFIG REQUIRED)
add_executable(fringe-server main.cc)
target_link_libraries(fringe-server PRIVATE fringe::core fringe::proto CLI11::CLI11 fringe_warnings)
