# One test executable per *_test.cc file, mirroring the source tree.
include(GoogleTest)

# hevsize_add_gtests(PREFIX GLOB_DIR [EXCLUDE file...] LIBS lib...): one test
# executable <PREFIX>_<name> per GLOB_DIR/*_test.cc, linked with LIBS and
# gtest_main/gmock, registered with gtest_discover_tests.
function(hevsize_add_gtests prefix dir)
  cmake_parse_arguments(ARG "" "" "EXCLUDE;LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*_test.cc)
  foreach(excluded ${ARG_EXCLUDE})
    list(REMOVE_ITEM sources ${excluded})
  endforeach()
  foreach(test_src ${sources})
    get_filename_component(name ${test_src} NAME_WE)
    set(target ${prefix}_${name})
    add_executable(${target} ${test_src})
    target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest_main GTest::gmock)
    gtest_discover_tests(${target} TEST_PREFIX "${target}." DISCOVERY_TIMEOUT 60)
  endforeach()
endfunction()

file(GLOB_RECURSE HEVSIZE_ENGINE_TESTS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/engine/*_test.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/tools/*_test.cc)

add_library(hevsize_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/test_support.cc)
target_link_libraries(hevsize_test_support PUBLIC hevsize_report hevsize_engine GTest::gtest GTest::gmock)
target_compile_definitions(hevsize_test_support PUBLIC
  HEVSIZE_SHARED_DIR="${HEVSIZE_SHARED_DIR}"
  HEVSIZE_ENGINE_BIN="$<TARGET_FILE:hevsize-engine>")

foreach(test_src ${HEVSIZE_ENGINE_TESTS})
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${test_src})
  string(REGEX REPLACE "\\.cc$" "" stem ${rel})
  string(REPLACE "/" "_" target ${stem})
  add_executable(${target} ${test_src})
  target_link_libraries(${target} PRIVATE hevsize_test_support GTest::gtest_main GTest::gmock)
  if(rel MATCHES "^tools/hevsize_engine/")
    target_link_libraries(${target} PRIVATE hevsize_engine_tool)
  elseif(rel MATCHES "^tools/cli/")
    target_link_libraries(${target} PRIVATE hevsize_cli_validators)
  endif()
  add_dependencies(${target} hevsize-engine)
  gtest_discover_tests(${target} TEST_PREFIX "${target}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# Include boundaries: no gRPC/protobuf/SQLite in the engine; nlopt.hpp only in
# the NLopt seam; sqlite3.h only in the store's SQL layer (server/store/sql/).
# The documentation: every docs/*.md page a source names exists, and the
# MkDocs site builds with --strict (a broken link or anchor fails).
add_test(NAME docs_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_check PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# ... and it fails on trees broken on purpose (tests/docs/fixtures/).
add_test(NAME docs_check_rejects_a_missing_page
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs.sh ${CMAKE_CURRENT_SOURCE_DIR}/docs/fixtures/broken_reference)
set_tests_properties(docs_check_rejects_a_missing_page PROPERTIES
  PASS_REGULAR_EXPRESSION "engine/bad.h:1: docs/design/missing[.]md does not exist")
add_test(NAME docs_check_rejects_a_broken_link
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs.sh ${CMAKE_CURRENT_SOURCE_DIR}/docs/fixtures/broken_link)
set_tests_properties(docs_check_rejects_a_broken_link PROPERTIES
  SKIP_RETURN_CODE 77 PASS_REGULAR_EXPRESSION "mkdocs build --strict failed")

add_test(NAME include_boundaries
  COMMAND ${CMAKE_COMMAND} -DROOT_DIR=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_include_boundaries.cmake)
# The check catches deliberate wrong includes (tests/include_boundaries/*):
# each bad tree must fail naming the file and the rule; the clean one passes.
foreach(case_and_pattern
    "engine_includes_grpc|engine/dp/bad_solver.h.*the engine must not include gRPC"
    "client_includes_server|client/bad_command.cc.*client/ and tools/ must not include server code"
    "client_links_server|client/CMakeLists.txt.*the client must not link server libraries"
    "second_sqlite_user|server/study/study_manager.cc.*may include sqlite3.h"
    "second_httplib_user|server/http/http_api.cc.*only server/http/http_server.cc may include httplib.h"
    "figures_includes_server|figures/bad_figure.cc.*figures/ must not include server/"
    "server_includes_client_commands|server/rpc/bad_service.cc.*client/commands.h.*may include from client/ only client/credentials.h"
    "server_layering|server/store/bad_store.cc.*server/rpc/sizing_service.h.*server/store/ may include only from"
    "server_reaches_sql|server/rpc/bad_query.cc.*server/store/sql/statement.h.*the store's internals"
    "server_flat_file|server/loose.cc.*every server source lives in a subsystem folder"
    "clean|include boundaries hold \\(1 files\\)")
  string(REPLACE "|" ";" parts "${case_and_pattern}")
  list(GET parts 0 case)
  list(GET parts 1 pattern)
  set(name include_boundaries_rejects_${case})
  if(case STREQUAL "clean")
    set(name include_boundaries_accepts_clean_tree)
  endif()
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} -DROOT_DIR=${CMAKE_CURRENT_SOURCE_DIR}/include_boundaries/${case}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_include_boundaries.cmake)
  set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${pattern}")
endforeach()

# ---- server: integration tests over the real hevsize-server ----
find_package(OpenSSL REQUIRED)  # test certificates (server/test_certificates.cc)
set(HEVSIZE_TEST_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/proto)
file(MAKE_DIRECTORY ${HEVSIZE_TEST_PROTO_OUT})
# Client stubs of the standard health and reflection protocols (Debian ships
# only their server side).
set(HEVSIZE_TEST_PROTO_SRCS)
foreach(stem grpc/health/v1/health grpc/reflection/v1alpha/reflection)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/proto/${stem}.proto)
  add_custom_command(
    OUTPUT ${HEVSIZE_TEST_PROTO_OUT}/${stem}.pb.cc ${HEVSIZE_TEST_PROTO_OUT}/${stem}.grpc.pb.cc
           ${HEVSIZE_TEST_PROTO_OUT}/${stem}.pb.h ${HEVSIZE_TEST_PROTO_OUT}/${stem}.grpc.pb.h
    COMMAND protobuf::protoc --cpp_out=${HEVSIZE_TEST_PROTO_OUT} --grpc_out=${HEVSIZE_TEST_PROTO_OUT}
            --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
            -I ${CMAKE_CURRENT_SOURCE_DIR}/proto ${src}
    DEPENDS ${src}
    COMMENT "protoc ${stem}.proto (test client)")
  list(APPEND HEVSIZE_TEST_PROTO_SRCS ${HEVSIZE_TEST_PROTO_OUT}/${stem}.pb.cc ${HEVSIZE_TEST_PROTO_OUT}/${stem}.grpc.pb.cc)
endforeach()
add_library(hevsize_server_test_support STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/server/server_process.cc ${CMAKE_CURRENT_SOURCE_DIR}/server/test_certificates.cc
  ${HEVSIZE_TEST_PROTO_SRCS})
target_include_directories(hevsize_server_test_support PUBLIC ${HEVSIZE_TEST_PROTO_OUT})
target_link_libraries(hevsize_server_test_support PUBLIC hevsize_proto hevsize_test_support gRPC::grpc++
                      OpenSSL::Crypto)
target_compile_definitions(hevsize_server_test_support PUBLIC HEVSIZE_SERVER_BIN="$<TARGET_FILE:hevsize-server>")

# The dashboard tests' HTTP client (cpp-httplib).
add_library(hevsize_http_test_client STATIC ${CMAKE_CURRENT_SOURCE_DIR}/server/http/http_client.cc)
target_link_libraries(hevsize_http_test_client PUBLIC GTest::gtest PRIVATE PkgConfig::CPPHTTPLIB)

# One test executable per server source file, in the folder of its subsystem
# (tests/server/<subsystem>/<file>_test.cc, target server_<file>_test; the SQL
# layer's tests/server/store/sql/<file>_test.cc are server_sql_<file>_test),
# each linked against its subsystem's library only; tests/server/*_test.cc are
# the integration tests against the real binary.
set(HEVSIZE_SERVER_TEST_LIBS
  common hevsize_server_common  store hevsize_store  observability hevsize_observability
  security hevsize_security  evaluation hevsize_evaluation  study hevsize_study  rpc hevsize_rpc
  http hevsize_http  app hevsize_server_app)
# Tests that also reach a subsystem above their own set
# HEVSIZE_SERVER_TEST_EXTRA_LIBS_<name>, with the reason (none today).
file(GLOB_RECURSE HEVSIZE_SERVER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/server/*_test.cc)
foreach(test_src ${HEVSIZE_SERVER_TESTS})
  get_filename_component(name ${test_src} NAME_WE)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR}/server ${test_src})
  get_filename_component(subdir ${rel} DIRECTORY)
  set(target server_${name})
  set(lib hevsize_http)  # the integration tests in tests/server/
  if(subdir STREQUAL "store/sql")
    set(target server_sql_${name})
    set(lib hevsize_store)
  elseif(subdir)
    list(FIND HEVSIZE_SERVER_TEST_LIBS ${subdir} i)
    if(i LESS 0)
      message(FATAL_ERROR "tests/server/${subdir}/: no subsystem library for this folder")
    endif()
    math(EXPR i "${i} + 1")
    list(GET HEVSIZE_SERVER_TEST_LIBS ${i} lib)
  endif()
  add_executable(${target} ${test_src})
  target_link_libraries(${target} PRIVATE hevsize_server_test_support ${lib} ${HEVSIZE_SERVER_TEST_EXTRA_LIBS_${name}}
                        GTest::gtest_main GTest::gmock)
  if(subdir STREQUAL "http")  # the dashboard's tests: an HTTP client
    target_link_libraries(${target} PRIVATE hevsize_http_test_client)
  endif()
  add_dependencies(${target} hevsize-server)
  gtest_discover_tests(${target} TEST_PREFIX "${target}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endforeach()

# The dashboard in headless Chromium (Selenium) against the real server
# during the default study, with a restart (tests/server/http/dashboard_browser_test.py);
# skipped (77) when chromium, chromedriver or python3-selenium are absent.
if(EXISTS /usr/bin/python3)
  add_test(NAME server_dashboard_browser
    COMMAND ${CMAKE_COMMAND} -E env
            "PYTHONPATH=${PROJECT_SOURCE_DIR}/client/python:${PROJECT_BINARY_DIR}/client/python"
            "HEVSIZE_SERVER_BIN=$<TARGET_FILE:hevsize-server>" PYTHONDONTWRITEBYTECODE=1
            /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/server/http/dashboard_browser_test.py -v)
  set_tests_properties(server_dashboard_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()

# ---- api: the proto <-> engine seam and proto3 JSON (no server) ----
hevsize_add_gtests(api ${CMAKE_CURRENT_SOURCE_DIR}/api LIBS hevsize_api hevsize_test_support)
# The one evaluations table and trajectory table as the four sources write
# them (engine CSV, hevsize export, the dashboard's endpoint, to_pandas()):
# Python, with the client's stubs (client/python/CMakeLists.txt).
if(HEVSIZE_PYTHON3 AND HEVSIZE_GRPC_PYTHON_PLUGIN)
  add_test(NAME api_evaluation_table_sources
    COMMAND ${CMAKE_COMMAND} -E env
            "PYTHONPATH=${PROJECT_SOURCE_DIR}/client/python:${PROJECT_BINARY_DIR}/client/python"
            "HEVSIZE_SERVER_BIN=$<TARGET_FILE:hevsize-server>" "HEVSIZE_CLIENT_BIN=$<TARGET_FILE:hevsize>"
            "HEVSIZE_ENGINE_BIN=$<TARGET_FILE:hevsize-engine>" PYTHONDONTWRITEBYTECODE=1
            ${HEVSIZE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/api/evaluation_table_sources_test.py -v)
  set_tests_properties(api_evaluation_table_sources PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()

# ---- figures: the SVG figures and the report page (no server) ----
hevsize_add_gtests(figures ${CMAKE_CURRENT_SOURCE_DIR}/figures LIBS hevsize_figures hevsize_test_support)


# ---- client: unit tests of the command helpers (no network) ----
hevsize_add_gtests(client ${CMAKE_CURRENT_SOURCE_DIR}/client
                   EXCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/client/hevsize_test.cc
                   LIBS hevsize_client_lib hevsize_test_support)

# The hevsize binary end to end against a real hevsize-server.
add_executable(client_hevsize_test ${CMAKE_CURRENT_SOURCE_DIR}/client/hevsize_test.cc)
target_link_libraries(client_hevsize_test PRIVATE hevsize_server_test_support GTest::gtest_main GTest::gmock)
target_compile_definitions(client_hevsize_test PRIVATE HEVSIZE_CLIENT_BIN="$<TARGET_FILE:hevsize>")
add_dependencies(client_hevsize_test hevsize hevsize-server hevsize-engine)  # the Pareto test runs hevsize-engine
gtest_discover_tests(client_hevsize_test TEST_PREFIX "client_hevsize_test." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# ---- install rules, the .deb and the deployment files ----
# cpack into a temporary directory (~5 s once the binaries are built; cpack
# builds `all` first when they are not).
find_program(HEVSIZE_DPKG_DEB dpkg-deb)
if(HEVSIZE_DPKG_DEB)
  add_test(NAME packaging_deb
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmake/packaging_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_VERSION})
  set_tests_properties(packaging_deb PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
endif()
# The Kubernetes manifests against the API schemas of the npm package
# kubernetes-models (deploy/validate_manifests.mjs); skipped when node or that
# package (HEVSIZE_K8S_NODE_MODULES) is absent.
set(HEVSIZE_K8S_NODE_MODULES "/tmp/k8s-validate/node_modules" CACHE PATH
    "node_modules holding kubernetes-models and yaml (npm install --prefix /tmp/k8s-validate ...)")
add_test(NAME deploy_validate_manifests
  COMMAND bash -c "command -v node >/dev/null && test -d \"$1/kubernetes-models\" || { echo 'node or kubernetes-models absent: skipped'; exit 77; }; NODE_MODULES=\"$1\" exec node \"$2\""
          validate ${HEVSIZE_K8S_NODE_MODULES} ${PROJECT_SOURCE_DIR}/deploy/validate_manifests.mjs)
set_tests_properties(deploy_validate_manifests PROPERTIES SKIP_RETURN_CODE 77)

# ---- server latency benchmark (a command that prints its figures; not in CTest) ----
if(HEVSIZE_BUILD_BENCHMARKS)
  add_executable(server_benchmark ${CMAKE_CURRENT_SOURCE_DIR}/bench/server_benchmark.cc)
  target_link_libraries(server_benchmark PRIVATE hevsize_server_test_support hevsize_rpc)
  add_dependencies(server_benchmark hevsize-server)
  # The server's RSS idle, after an EvaluateDesign load, with and without the
  # return of freed memory (docs/benchmarks/memory.md).
  add_executable(memory_benchmark ${CMAKE_CURRENT_SOURCE_DIR}/bench/memory_benchmark.cc)
  target_link_libraries(memory_benchmark PRIVATE hevsize_server_test_support)
  add_dependencies(memory_benchmark hevsize-server)
  # 1000 open WatchStudy streams + 16 evaluating clients: GetStudy / health latency, server threads.
  add_executable(watch_load_benchmark ${CMAKE_CURRENT_SOURCE_DIR}/bench/watch_load_benchmark.cc)
  target_link_libraries(watch_load_benchmark PRIVATE hevsize_server_test_support)
  add_dependencies(watch_load_benchmark hevsize-server)
  # The dashboard with 100 000 stored evaluations: page requests, headless Chromium, live delay.
  add_executable(dashboard_benchmark ${CMAKE_CURRENT_SOURCE_DIR}/bench/dashboard_benchmark.cc)
  target_link_libraries(dashboard_benchmark PRIVATE hevsize_server_test_support hevsize_rpc
                        hevsize_http_test_client)
  add_dependencies(dashboard_benchmark hevsize-server)
  # Study wall time alone vs a coordinator with 1, 2, 4 evaluator processes
  # (pinned), and the per-remote-evaluation overhead (docs/design/scale-out.md).
  add_executable(scale_out_benchmark ${CMAKE_CURRENT_SOURCE_DIR}/bench/scale_out_benchmark.cc)
  target_link_libraries(scale_out_benchmark PRIVATE hevsize_server_test_support hevsize_rpc)
  add_dependencies(scale_out_benchmark hevsize-server)
endif()

# ---- fuzz: the conversion seam and the cycle parser ----
# The checks (fuzz/fuzz_checks.h) are shared by the seeded random-message
# driver, which CTest runs for a fixed budget (at most 200 000 inputs or
# 20 s), and by the coverage-guided libFuzzer targets fuzz_<name>_libfuzzer
# (clang, -DHEVSIZE_LIBFUZZER=ON), which deploy/test.sh runs over their seed
# corpora tests/fuzz/corpus/fuzz_<name>/ (docs/design/testing.md).
add_library(hevsize_fuzz_checks STATIC ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_checks.cc)
target_link_libraries(hevsize_fuzz_checks PUBLIC hevsize_api)
add_executable(fuzz_convert ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/convert_fuzz.cc)
target_link_libraries(fuzz_convert PRIVATE hevsize_fuzz_checks)
add_test(NAME fuzz_convert_seeded COMMAND fuzz_convert --seed 20261215 --runs 200000 --max-seconds 20)
set_tests_properties(fuzz_convert_seeded PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "without a crash")
# The committed corpus of the proto target is what the generator writes.
add_test(NAME fuzz_proto_corpus_is_current
  COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:fuzz_convert>
          -DCORPUS=${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/fuzz_proto_convert
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/fuzz_proto_corpus
          -P ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/check_proto_corpus.cmake)
option(HEVSIZE_LIBFUZZER "Build the libFuzzer targets fuzz_*_libfuzzer (clang only)" OFF)
# hevsize_add_libfuzzer(NAME SOURCE LIBS...): the libFuzzer target
# fuzz_NAME_libfuzzer (ASan + libFuzzer); its corpus is fuzz/corpus/fuzz_NAME/.
function(hevsize_add_libfuzzer name source)
  if(NOT (HEVSIZE_LIBFUZZER AND CMAKE_CXX_COMPILER_ID MATCHES "Clang"))
    return()
  endif()
  set(target fuzz_${name}_libfuzzer)
  add_executable(${target} ${source})
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address)
  target_link_libraries(${target} PRIVATE ${ARGN})
endfunction()
hevsize_add_libfuzzer(cycle_csv ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/cycle_csv_fuzz.cc hevsize_fuzz_checks)
hevsize_add_libfuzzer(spec_json ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/spec_json_fuzz.cc hevsize_fuzz_checks)
hevsize_add_libfuzzer(proto_convert ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/proto_convert_fuzz.cc hevsize_fuzz_checks)

# ---- fuzz: the evaluator role's admission (EvaluateBatch) ----
# Input: a serialized EvaluateBatchRequest -> AdmitEvaluateBatch (the
# coordinator's AdmitEvaluation inside). The seeded driver runs the
# committed corpus (tests/fuzz/corpus/fuzz_evaluate_batch, written by
# `fuzz_evaluate_batch --write-corpus DIR`) and its mutations in CTest (at
# most 50 000 inputs or 20 s); -DHEVSIZE_LIBFUZZER=ON with clang also builds
# fuzz_evaluate_batch_libfuzzer, which deploy/test.sh runs like the others.
add_executable(fuzz_evaluate_batch ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/evaluate_batch_fuzz.cc)
target_link_libraries(fuzz_evaluate_batch PRIVATE hevsize_evaluation hevsize_fuzz_checks)
add_test(NAME fuzz_evaluate_batch_seeded
         COMMAND fuzz_evaluate_batch --corpus ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/fuzz_evaluate_batch
                 --seed 20261225 --runs 50000 --max-seconds 20)
set_tests_properties(fuzz_evaluate_batch_seeded PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "without a crash")
if(HEVSIZE_LIBFUZZER AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(fuzz_evaluate_batch_libfuzzer ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/evaluate_batch_fuzz.cc)
  target_compile_definitions(fuzz_evaluate_batch_libfuzzer PRIVATE HEVSIZE_LIBFUZZER)
  target_compile_options(fuzz_evaluate_batch_libfuzzer PRIVATE -fsanitize=fuzzer,address)
  target_link_options(fuzz_evaluate_batch_libfuzzer PRIVATE -fsanitize=fuzzer,address)
  target_link_libraries(fuzz_evaluate_batch_libfuzzer PRIVATE hevsize_evaluation hevsize_fuzz_checks)
endif()
if(HEVSIZE_BUILD_BENCHMARKS)
  # The Latin hypercube's time and peak RSS against the study pricing
  # (docs/benchmarks/study-admission.md; a command, not in CTest).
  add_executable(study_admission_measure ${CMAKE_CURRENT_SOURCE_DIR}/bench/study_admission_measure.cc)
  target_link_libraries(study_admission_measure PRIVATE hevsize_evaluation)
endif()
