# The image-file adapter: the one place that includes OpenImageIO, behind a
# plain interface (client/image_file.h). Kept out of fringe::core.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
# Output paths without an image library: what the thin CLI needs to check
# and write the files the server encodes (issue 21).
add_library(fringe_output_path STATIC output_path.cc)
target_include_directories(fringe_output_path PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fringe_output_path PUBLIC fringe::core PRIVATE fringe_warnings)

add_library(fringe_image_io STATIC image_file.cc figure.cc)
add_library(fringe::image_io ALIAS fringe_image_io)
target_include_directories(fringe_image_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fringe_image_io PUBLIC fringe::core fringe_output_path
                      PRIVATE PkgConfig::OIIO fringe_warnings)

find_package(CLI11 CONFIG REQUIRED)

find_package(gRPC CONFIG REQUIRED)

# How the client reaches its server(s): replicas, TLS, tokens, retries.
add_library(fringe_channel STATIC channel.cc)
add_library(fringe::channel ALIAS fringe_channel)
target_include_directories(fringe_channel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fringe_channel PUBLIC fringe::core gRPC::grpc++ PRIVATE fringe_warnings)

# fringe: the thin CLI client of fringe-server. No image library: the
# server encodes EXR, TIFF and PNG files and the CLI writes their bytes.
# gRPC, protobuf and abseil come from Debian's static archives (their -dev
# packages ship them), so a call loads 9 shared libraries, not 57: `fringe
# --version` takes 8-9 ms instead of 15, `fringe health` 17-21 instead of 22
# (0.36-0.46 s with OpenImageIO). Its own libraries are linked as archives
# (their usage requirements would bring the shared gRPC back, and two
# protobufs in one process is undefined). tests/build checks what it loads.
# Sanitizer builds link it shared: their leak suppressions name the shared
# libraries (tests/lsan.supp).
if(FRINGE_SANITIZE)
  set(static_cli_default OFF)
else()
  set(static_cli_default ON)
endif()
option(FRINGE_STATIC_CLI "Link the CLI's gRPC, protobuf and abseil statically" ${static_cli_default})
add_executable(fringe main.cc load.cc scene_file.cc)
if(FRINGE_STATIC_CLI)
  get_target_property(proto_kind fringe_proto TYPE)
  get_target_property(channel_kind fringe_channel TYPE)
  if(NOT proto_kind STREQUAL "STATIC_LIBRARY" OR NOT channel_kind STREQUAL "STATIC_LIBRARY")
    message(FATAL_ERROR "FRINGE_STATIC_CLI needs fringe_proto and fringe_channel static")
  endif()
  pkg_check_modules(GRPC_STATIC REQUIRED grpc++ protobuf)
  set(static_grpc ${GRPC_STATIC_STATIC_LIBRARIES})
  list(REMOVE_ITEM static_grpc ssl crypto dl z atomic pthread m rt)
  list(TRANSFORM static_grpc PREPEND "-l")
  find_package(OpenSSL REQUIRED)
  find_package(ZLIB REQUIRED)
  find_package(Threads REQUIRED)
  target_include_directories(fringe PRIVATE
    $<TARGET_PROPERTY:fringe_proto,INTERFACE_INCLUDE_DIRECTORIES>
    $<TARGET_PROPERTY:fringe_channel,INTERFACE_INCLUDE_DIRECTORIES>
    $<TARGET_PROPERTY:fringe_assets,INTERFACE_INCLUDE_DIRECTORIES>)
  add_dependencies(fringe fringe_proto fringe_channel fringe_assets)
  target_link_libraries(fringe PRIVATE
    $<TARGET_FILE:fringe_proto> $<TARGET_FILE:fringe_channel> $<TARGET_FILE:fringe_assets>
    fringe_output_path CLI11::CLI11 fringe_warnings
    -Wl,-Bstatic ${static_grpc} -Wl,-Bdynamic
    OpenSSL::SSL OpenSSL::Crypto ZLIB::ZLIB ${CMAKE_DL_LIBS} Threads::Threads atomic)
else()
  target_link_libraries(fringe PRIVATE fringe::proto fringe::channel fringe_output_path
                        fringe_assets CLI11::CLI11 fringe_warnings)
endif()

# fringe-demo: the core demo the README's main command runs.
add_executable(fringe-demo core_demo.cc)
target_link_libraries(fringe-demo PRIVATE fringe::core fringe::image_io CLI11::CLI11 fringe_warnings)
add_subdirectory(python)
