# The Python client (import fringe), assembled in build/python/: these
# sources, the version, and the gRPC stubs generated from proto/ with
# Debian's protoc and grpc_python_plugin. Tests put build/python on
# PYTHONPATH; deploy/install-python-client.sh installs it from there.
find_program(GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)
find_program(PROTOC protoc REQUIRED)
set(FRINGE_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "the Python client's package root")
set(py ${FRINGE_PYTHON_DIR})
set(proto_dir ${PROJECT_SOURCE_DIR}/proto)

configure_file(fringe/_version.py.in ${py}/fringe/_version.py @ONLY)

set(sources __init__.py client.py errors.py results.py scene.py)
set(copied ${py}/pyproject.toml)
add_custom_command(OUTPUT ${py}/pyproject.toml
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml ${py}/
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml)
foreach(f ${sources})
  add_custom_command(OUTPUT ${py}/fringe/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/fringe/${f} ${py}/fringe/
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fringe/${f})
  list(APPEND copied ${py}/fringe/${f})
endforeach()

add_custom_command(
  OUTPUT ${py}/fringe/v1/fringe_pb2.py ${py}/fringe/v1/fringe_pb2_grpc.py ${py}/fringe/v1/__init__.py
  COMMAND ${CMAKE_COMMAND} -E make_directory ${py}/fringe/v1
  COMMAND ${PROTOC} -I${proto_dir} --python_out=${py} --grpc_python_out=${py}
          --plugin=protoc-gen-grpc_python=${GRPC_PYTHON_PLUGIN} ${proto_dir}/fringe/v1/fringe.proto
  COMMAND ${CMAKE_COMMAND} -E touch ${py}/fringe/v1/__init__.py
  DEPENDS ${proto_dir}/fringe/v1/fringe.proto
  COMMENT "Python client: stubs from proto/")
# (grpc.health.v1 is encoded by hand in client.py: stubs of our own would
# clash with grpcio-health-checking's in protobuf's descriptor pool.)
add_custom_target(fringe_python ALL DEPENDS ${copied} ${py}/fringe/v1/fringe_pb2_grpc.py)
