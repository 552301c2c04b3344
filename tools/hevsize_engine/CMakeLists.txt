# hevsize-engine, the offline tool: its commands and command line (CLI11) as a
# library (tested in tests/tools/hevsize_engine), and main.
add_library(hevsize_engine_tool STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/basic_commands.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/dp_commands.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/study_command.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/pareto_command.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/trace_command.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/control_command.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/command_line.cc)
target_link_libraries(hevsize_engine_tool PUBLIC hevsize_api hevsize_report hevsize_engine hevsize_cli_validators)
add_executable(hevsize-engine ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
target_link_libraries(hevsize-engine PRIVATE hevsize_engine_tool)
