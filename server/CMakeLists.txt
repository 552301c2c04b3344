# The sizing server, one library per subsystem folder. The graph (each arrow
# "uses"; enforced on the sources by tests/check_include_boundaries.cmake and
# drawn in docs/design/architecture.md):
#
#   common  <-  store  <-  evaluation  <-  study  <-  rpc  <-  http  <-  app
#   common  <-  observability  <-  evaluation, rpc
#   common  <-  security  <-  rpc, http
#
# engine/ (hevsize_engine), api/ (hevsize_api, hevsize_proto) and the client's
# channel credentials (hevsize_client_channel) come from below.
find_package(OpenSSL REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPHTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

# common/: the clock, the lock annotations (Abseil's, found through gRPC's
# package config) and SHA-256 (OpenSSL's EVP digest).
add_library(hevsize_server_common STATIC common/sha256.cc common/memory.cc)
target_link_libraries(hevsize_server_common
  PUBLIC hevsize_engine Threads::Threads absl::core_headers
  PRIVATE OpenSSL::Crypto absl::strings)

# store/: the SQLite store. Only its SQL layer (store/sql/connection.cc,
# store/sql/statement.cc) includes sqlite3.h.
add_library(hevsize_store STATIC
  store/sql/connection.cc store/sql/statement.cc store/store_schema.cc store/page_token.cc
  store/write_queue.cc store/store_rows.cc store/store.cc store/store_writes.cc)
target_link_libraries(hevsize_store
  PUBLIC hevsize_server_common SQLite::SQLite3
  PRIVATE absl::strings)

# observability/: metrics (Debian's prometheus-cpp, core and pull; only
# metrics.cc includes its headers) and the health probe client.
add_library(hevsize_observability STATIC observability/metrics.cc observability/process_metrics.cc
            observability/health_probe.cc)
target_link_libraries(hevsize_observability
  PUBLIC hevsize_server_common gRPC::grpc++
  PRIVATE prometheus-cpp::core prometheus-cpp::pull)

# security/: bearer tokens (CRYPTO_memcmp; gRPC core's C security API for the
# token check on plaintext ports) and TLS certificates (PEM, X509).
add_library(hevsize_security STATIC security/auth.cc security/tls.cc)
target_link_libraries(hevsize_security
  PUBLIC hevsize_server_common gRPC::grpc++ gRPC::grpc
  PRIVATE OpenSSL::Crypto)

# evaluation/: fingerprints, the cycle registry, the evaluation cache, request
# pricing (admission), the remote evaluators (dialled with the client's
# channel credentials, client/credentials.h) and the evaluator role's service.
add_library(hevsize_evaluation STATIC
  evaluation/fingerprint.cc evaluation/cycle_registry.cc evaluation/evaluation_cache.cc
  evaluation/request_pricing.cc evaluation/remote_evaluator.cc evaluation/evaluator_service.cc)
target_link_libraries(hevsize_evaluation
  PUBLIC hevsize_store hevsize_observability hevsize_api hevsize_proto hevsize_client_channel gRPC::grpc++)

# study/: the study records and the study manager (the outer loop's driver).
add_library(hevsize_study STATIC study/study_record.cc study/legacy_spec_json.cc study/study_manager.cc)
target_link_libraries(hevsize_study PUBLIC hevsize_evaluation)

# rpc/: the public gRPC service, its WatchStudy reactor, the readers of the
# stored results, the statuses its handlers share and the RPC logging
# interceptor.
add_library(hevsize_rpc STATIC
  rpc/sizing_service.cc rpc/watch_reactor.cc rpc/stored_results.cc rpc/rpc_status.cc rpc/rpc_logging.cc
  rpc/malformed_request.cc)
target_compile_definitions(hevsize_rpc PRIVATE HEVSIZE_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
target_link_libraries(hevsize_rpc PUBLIC hevsize_study hevsize_security)

# http/: the dashboard (hevsize-server --http-listen): cpp-httplib (Debian
# libcpp-httplib-dev 0.11; its pkg-config file carries the OpenSSL, zlib and
# Brotli flags its shared library was built with). Only http_server.cc
# includes httplib.h. The page's files (http/dashboard/) are embedded at
# build time by cmake/embed_files.cmake.
set(HEVSIZE_DASHBOARD_FILES index.html dashboard.js dashboard.css)
set(HEVSIZE_DASHBOARD_ASSETS_CC ${CMAKE_CURRENT_BINARY_DIR}/dashboard_assets.cc)
set(_hevsize_dashboard_paths)
foreach(f ${HEVSIZE_DASHBOARD_FILES})
  list(APPEND _hevsize_dashboard_paths ${CMAKE_CURRENT_SOURCE_DIR}/http/dashboard/${f})
endforeach()
string(REPLACE ";" "\\;" _hevsize_dashboard_list "${HEVSIZE_DASHBOARD_FILES}")
add_custom_command(
  OUTPUT ${HEVSIZE_DASHBOARD_ASSETS_CC}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${HEVSIZE_DASHBOARD_ASSETS_CC} -DBASE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/http/dashboard
          "-DFILES=${_hevsize_dashboard_list}" -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${_hevsize_dashboard_paths} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the dashboard page (server/http/dashboard/)")
add_library(hevsize_http STATIC
  http/http_api.cc http/http_events.cc http/http_figures.cc http/http_gate.cc http/http_server.cc ${HEVSIZE_DASHBOARD_ASSETS_CC})
target_link_libraries(hevsize_http PUBLIC hevsize_rpc hevsize_figures PRIVATE PkgConfig::CPPHTTPLIB)

# app/: the composition root: the server's flags, the coordinator and
# evaluator roles, and main. Reflection only in the server binary: the tests
# compile their own client stubs of grpc.reflection.v1alpha, whose
# descriptors would clash with the plugin library's in one process.
add_library(hevsize_server_app STATIC
  app/server_config.cc app/listener.cc app/evaluator.cc app/coordinator.cc app/run.cc app/admin.cc)
target_link_libraries(hevsize_server_app PUBLIC hevsize_http PRIVATE hevsize_cli_validators)
add_executable(hevsize-server app/main.cc)
target_link_libraries(hevsize-server PRIVATE hevsize_server_app gRPC::grpc++_reflection)
