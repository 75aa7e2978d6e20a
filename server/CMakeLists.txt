# fringe-server: the gRPC service. fringe_service holds the proto <-> core
# conversion and the service itself, so tests run it in-process too.
find_package(CLI11 CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(gRPC CONFIG REQUIRED)

find_package(ZLIB REQUIRED)

add_library(fringe_service STATIC convert.cc renderer_service.cc wdf_cache.cc)
target_include_directories(fringe_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fringe_service PUBLIC fringe::core fringe::proto fringe::image_io
                      spdlog::spdlog PRIVATE ZLIB::ZLIB fringe_warnings)

add_executable(fringe-server main.cc)
target_link_libraries(fringe-server PRIVATE fringe_service gRPC::grpc++_reflection CLI11::CLI11
                      fringe_warnings)
