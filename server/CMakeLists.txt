# The sizing server: conversion seam, SQLite store, evaluation cache, study
# manager, gRPC service, and hevsize-server.

# proto <-> engine, the one seam (also used by the client).
add_library(hevsize_server_convert STATIC convert.cc)
target_link_libraries(hevsize_server_convert PUBLIC hevsize_engine hevsize_proto)

# The only code that includes sqlite3.h.
add_library(hevsize_store STATIC store.cc sha256.cc)
target_link_libraries(hevsize_store PUBLIC hevsize_engine SQLite::SQLite3 Threads::Threads)

add_library(hevsize_server_lib STATIC
  fingerprint.cc cycle_registry.cc evaluation_cache.cc study_manager.cc sizing_service.cc)
target_link_libraries(hevsize_server_lib PUBLIC
  hevsize_store hevsize_server_convert hevsize_cli hevsize_proto gRPC::grpc++)

# Flags: CLI11 (header only; Debian libcli11-dev).
find_package(CLI11 2.1 CONFIG REQUIRED)
add_executable(hevsize-server main.cc rpc_logging.cc)
# Reflection only in the server binary: the tests compile their own client
# stubs of grpc.reflection.v1alpha, whose descriptors would clash with the
# plugin library's in one process.
target_link_libraries(hevsize-server PRIVATE hevsize_server_lib CLI11::CLI11 gRPC::grpc++_reflection)
