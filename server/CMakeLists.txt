# The sizing server: conversion seam, SQLite store, evaluation cache, study
# manager, gRPC service, and hevsize-server.

# The store. Only its SQL layer (sql/connection.cc, sql/statement.cc)
# includes sqlite3.h. SHA-256 is OpenSSL's EVP digest; hex and string helpers
# and the thread-safety annotations (server/mutex.h) are Abseil's (found
# through gRPC's package config).
find_package(OpenSSL REQUIRED)
add_library(hevsize_store STATIC
  sql/connection.cc sql/statement.cc store_schema.cc page_token.cc write_queue.cc store.cc sha256.cc)
target_link_libraries(hevsize_store
  PUBLIC hevsize_engine SQLite::SQLite3 Threads::Threads absl::core_headers
  PRIVATE OpenSSL::Crypto absl::strings)

# Metrics (server/metrics.cc) are Debian's prometheus-cpp: the core library
# and its pull (HTTP /metrics) endpoint. Only metrics.cc includes its headers.
find_package(prometheus-cpp CONFIG REQUIRED)
add_library(hevsize_server_lib STATIC
  fingerprint.cc cycle_registry.cc evaluation_cache.cc study_record.cc study_manager.cc request_pricing.cc
  sizing_service.cc metrics.cc health_probe.cc auth.cc tls.cc)
target_compile_definitions(hevsize_server_lib PRIVATE HEVSIZE_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
# auth.cc and tls.cc: tokens (CRYPTO_memcmp) and certificate checks (PEM,
# X509) through OpenSSL; gRPC core's C security API for the token check on
# plaintext ports.
target_link_libraries(hevsize_server_lib PUBLIC
  hevsize_store hevsize_api hevsize_proto gRPC::grpc++ gRPC::grpc OpenSSL::Crypto
  PRIVATE prometheus-cpp::core prometheus-cpp::pull)

add_executable(hevsize-server main.cc rpc_logging.cc)
# Reflection only in the server binary: the tests compile their own client
# stubs of grpc.reflection.v1alpha, whose descriptors would clash with the
# plugin library's in one process.
target_link_libraries(hevsize-server PRIVATE hevsize_server_lib hevsize_cli_validators gRPC::grpc++_reflection)
