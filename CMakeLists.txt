# hevsize: optimal sizing and energy management of a heavy parallel hybrid truck.
cmake_minimum_required(VERSION 3.25)
project(hevsize VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

option(HEVSIZE_BUILD_TESTS "Build the unit and integration tests" ON)
option(HEVSIZE_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(HEVSIZE_TSAN "Build with ThreadSanitizer" OFF)

if(HEVSIZE_TSAN)
  add_compile_options(-fsanitize=thread -g)
  add_link_options(-fsanitize=thread)
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# engine/common/version.h holds the version string that --version and
# GetServerInfo print; it must agree with project(VERSION).
file(STRINGS "${PROJECT_SOURCE_DIR}/engine/common/version.h" _hevsize_version_line REGEX "kVersion\\[\\] = ")
if(NOT _hevsize_version_line MATCHES "\"${PROJECT_VERSION}\"")
  message(FATAL_ERROR "engine/common/version.h (${_hevsize_version_line}) disagrees with project(VERSION ${PROJECT_VERSION})")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
# Command lines of the three binaries (header only; Debian libcli11-dev).
find_package(CLI11 2.1 CONFIG REQUIRED)

include_directories(${PROJECT_SOURCE_DIR})

# The directory holding the project-external data (paper, cycles, maps). Tests
# read it when it exists and skip with a message when it does not.
set(HEVSIZE_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "shared/ data directory")

add_subdirectory(engine)
add_subdirectory(proto)
add_subdirectory(api)
add_subdirectory(figures)
add_subdirectory(tools/cli)
add_subdirectory(server)
add_subdirectory(client)
add_subdirectory(tools/hevsize_engine)
include(cmake/packaging.cmake)  # install() rules and the CPack .deb

if(HEVSIZE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(HEVSIZE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests/bench)
endif()
# The Python client's stubs (target hevsize_python) and tests; after
# enable_testing() so that its CTest tests register.
add_subdirectory(client/python)
# The Octave/MATLAB toolbox's tests (it reuses HEVSIZE_PYTHON3 and the Python
# tests' server fixture).
add_subdirectory(client/matlab)
