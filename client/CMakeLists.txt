# The command-line client `hevsize`: invocation (channel, deadlines, retries),
# render (replies as text, CSV, JSON), watch (the reconnecting stream) and
# commands (CLI11 command line, inputs, the commands; the study and the
# evaluation commands in commands_study.cc and commands_evaluations.cc) and report (the files of
# `hevsize report`, drawn by hevsize_figures) as a library unit-tested
# in tests/client, and main. It links no server code: the proto<->engine seam
# (api/, hevsize_api) is shared with the server.

# The channel (invocation: channel arguments, deadlines, retries) and its
# credentials (TLS, the bearer token) as a library of their own: the server's
# coordinator dials its evaluators with the same credentials
# (server/evaluation/remote_evaluator.cc, docs/design/scale-out.md).
add_library(hevsize_client_channel STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/invocation.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/credentials.cc)
target_link_libraries(hevsize_client_channel PUBLIC hevsize_proto hevsize_api gRPC::grpc++)

add_library(hevsize_client_lib STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/render.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/watch.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/commands.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/commands_study.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/commands_evaluations.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/report.cc)
target_link_libraries(hevsize_client_lib PUBLIC hevsize_client_channel hevsize_proto hevsize_api hevsize_report hevsize_figures gRPC::grpc++ hevsize_cli_validators)

add_executable(hevsize ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
target_link_libraries(hevsize PRIVATE hevsize_client_lib)
