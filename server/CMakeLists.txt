# fringe-server: the gRPC service and the HTTP/JSON gateway over one
# ServiceCore. fringe_service holds the proto <-> core conversion, the core,
# both transports and the embedded dashboard, so tests run it in-process too.
find_package(CLI11 CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)

find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED)

# The dashboard and the example scenes, compiled in (web_assets.h).
file(GLOB FRINGE_WEB_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/*)
file(GLOB FRINGE_EXAMPLE_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/*.json)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
          -DWEB_DIR=${CMAKE_CURRENT_SOURCE_DIR}/web -DEXAMPLES_DIR=${PROJECT_SOURCE_DIR}/examples
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${FRINGE_WEB_FILES} ${FRINGE_EXAMPLE_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the dashboard and example scenes")

# Their own library: the CLI's `fringe examples` links it too.
add_library(fringe_assets STATIC ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc)
target_include_directories(fringe_assets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fringe_assets PRIVATE fringe_warnings)

add_library(fringe_service STATIC auth.cc convert.cc listen_address.cc service_core.cc metrics.cc output_file.cc
                                  renderer_service.cc
                                  disk_tier.cc http_gateway.cc peer_socket.cc redis_tier.cc wdf_cache.cc)
target_include_directories(fringe_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fringe_service PUBLIC fringe::core fringe::proto fringe::image_io fringe_assets
                      spdlog::spdlog prometheus-cpp::core
                      PRIVATE PkgConfig::HTTPLIB PkgConfig::HIREDIS OpenSSL::SSL OpenSSL::Crypto ZLIB::ZLIB fringe_warnings)

add_executable(fringe-server main.cc)
target_link_libraries(fringe-server PRIVATE fringe_service gRPC::grpc++_reflection CLI11::CLI11
                      fringe_warnings)
