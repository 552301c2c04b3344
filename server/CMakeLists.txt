# The sizing server: conversion seam, SQLite store, evaluation cache, study
# manager, gRPC service, and hevsize-server.

# The only code that includes sqlite3.h.
add_library(hevsize_store STATIC store.cc sha256.cc)
target_link_libraries(hevsize_store PUBLIC hevsize_engine SQLite::SQLite3 Threads::Threads)

add_library(hevsize_server_lib STATIC
  fingerprint.cc cycle_registry.cc evaluation_cache.cc study_record.cc study_manager.cc sizing_service.cc)
target_compile_definitions(hevsize_server_lib PRIVATE HEVSIZE_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
target_link_libraries(hevsize_server_lib PUBLIC
  hevsize_store hevsize_api hevsize_proto gRPC::grpc++)

add_executable(hevsize-server main.cc)
# Reflection only in the server binary: the tests compile their own client
# stubs of grpc.reflection.v1alpha, whose descriptors would clash with the
# plugin library's in one process.
target_link_libraries(hevsize-server PRIVATE hevsize_server_lib hevsize_cli gRPC::grpc++_reflection)
