# One test executable per *_test.cc file, mirroring the source tree.
include(GoogleTest)

file(GLOB_RECURSE HEVSIZE_ENGINE_TESTS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/engine/*_test.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cc)

add_library(hevsize_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/test_support.cc)
target_link_libraries(hevsize_test_support PUBLIC hevsize_cli hevsize_engine GTest::gtest)
target_compile_definitions(hevsize_test_support PUBLIC
  HEVSIZE_SHARED_DIR="${HEVSIZE_SHARED_DIR}"
  HEVSIZE_ENGINE_BIN="$<TARGET_FILE:hevsize-engine>")

foreach(test_src ${HEVSIZE_ENGINE_TESTS})
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${test_src})
  string(REGEX REPLACE "\\.cc$" "" stem ${rel})
  string(REPLACE "/" "_" target ${stem})
  add_executable(${target} ${test_src})
  target_link_libraries(${target} PRIVATE hevsize_test_support GTest::gtest_main GTest::gmock)
  add_dependencies(${target} hevsize-engine)
  gtest_discover_tests(${target} TEST_PREFIX "${target}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# The engine must include no gRPC, protobuf or SQLite header, and only one file
# may include nlopt.hpp.
add_test(NAME engine_include_boundaries
  COMMAND ${CMAKE_COMMAND} -DENGINE_DIR=${PROJECT_SOURCE_DIR}/engine
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_include_boundaries.cmake)
