# The command-line client `hevsize`: its commands as a library (unit-tested in
# tests/client), and main. ParseFlags and ParseDesignArgument come from
# hevsize_cli; the spec and design conversion from hevsize_api.
find_package(gRPC CONFIG REQUIRED)

add_library(hevsize_client_lib STATIC ${CMAKE_CURRENT_SOURCE_DIR}/client_commands.cc)
target_link_libraries(hevsize_client_lib PUBLIC hevsize_proto hevsize_api hevsize_cli gRPC::grpc++)

add_executable(hevsize ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
target_link_libraries(hevsize PRIVATE hevsize_client_lib)
