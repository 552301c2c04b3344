# CLI11 validators shared by the command lines of hevsize-engine and hevsize.
add_library(hevsize_cli_validators STATIC validators.cc)
target_link_libraries(hevsize_cli_validators PUBLIC hevsize_engine CLI11::CLI11)
