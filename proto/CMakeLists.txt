# fringe::proto — the fringe.v1 messages and gRPC stubs, built once and linked
# by the server and the client, plus their JSON form (json.h).
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

add_library(fringe_proto STATIC fringe/v1/fringe.proto grpc/health/v1/health.proto json.cc)
add_library(fringe::proto ALIAS fringe_proto)
# (json.cc names the nearest field from core/fringe/base/nearest_name.h.)
target_link_libraries(fringe_proto PUBLIC protobuf::libprotobuf gRPC::grpc++ fringe::core)
# Generated code includes paths relative to the binary dir.
target_include_directories(fringe_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
protobuf_generate(TARGET fringe_proto IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR})
protobuf_generate(TARGET fringe_proto LANGUAGE grpc IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>")
