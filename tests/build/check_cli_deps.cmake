# Fails if the thin CLI loads an image library, or more than MAX_LIBS shared
# libraries (16 when gRPC is static, 80 in sanitizer builds) (issue 21: it had loaded 309, 260 of them through
# OpenImageIO, and took 0.36-0.46 s to print its version; gRPC, protobuf
# and abseil are linked statically).
# -DBINARY=<the fringe CLI> -DMAX_LIBS=<bound> -DSTATIC=<FRINGE_STATIC_CLI>
execute_process(COMMAND ldd "${BINARY}" OUTPUT_VARIABLE libs RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ldd ${BINARY} failed")
endif()
if(libs MATCHES "libOpenImageIO|libgdal|libopencv|libOpenEXR|libtiff|libpng")
  message(FATAL_ERROR "the CLI loads an image library (the server encodes files):\n${libs}")
endif()
if(STATIC AND libs MATCHES "libgrpc|libprotobuf|libabsl")
  message(FATAL_ERROR "the CLI loads gRPC, protobuf or abseil as shared libraries:\n${libs}")
endif()
string(REGEX MATCHALL "\n" lines "\n${libs}")
list(LENGTH lines n)
if(n GREATER MAX_LIBS)
  message(FATAL_ERROR "the CLI loads ${n} shared libraries, over ${MAX_LIBS}:\n${libs}")
endif()
message(STATUS "${BINARY}: ${n} shared libraries, no image library")
