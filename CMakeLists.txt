cmake_minimum_required(VERSION 3.25)
project(fringe VERSION 0.1.0 DESCRIPTION "Wave optics in a ray world" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FRINGE_WERROR "Treat compiler warnings as errors (CI sets this)" OFF)
option(FRINGE_BUILD_TESTS "Build the tests" ON)
option(FRINGE_BUILD_BENCHMARKS "Build the benchmarks" ON)

# Sanitizer builds (deploy/sanitize.sh): "address,undefined" or "thread".
set(FRINGE_SANITIZE "" CACHE STRING "Build with -fsanitize=<this> (address,undefined | thread)")
# FRINGE_FUZZ (clang only, deploy/fuzz.sh): libFuzzer coverage on every
# target, and the fuzz targets of tests/fuzz.
option(FRINGE_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(FRINGE_FUZZ)
  set(FRINGE_SANITIZE "fuzzer-no-link,address,undefined")
endif()
if(FRINGE_SANITIZE)
  add_compile_options(-fsanitize=${FRINGE_SANITIZE} -fno-omit-frame-pointer -g
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${FRINGE_SANITIZE})
endif()

# Binaries land in build/bin/.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_library(fringe_warnings INTERFACE)
target_compile_options(fringe_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
  -Wno-missing-field-initializers  # designated initializers may skip defaulted fields
  $<$<BOOL:${FRINGE_WERROR}>:-Werror>)

find_package(PkgConfig REQUIRED)
add_compile_definitions(FRINGE_VERSION="${PROJECT_VERSION}")

add_subdirectory(core)
add_subdirectory(proto)
add_subdirectory(client)
add_subdirectory(server)
if(FRINGE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FRINGE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
