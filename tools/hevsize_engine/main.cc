// Copyright 2026 The hevsize Authors.
//
// hevsize-engine: the offline tool for people and scripts without a server
// (command_line.h; `hevsize-engine --help` lists the commands).
#include <string>
#include <vector>

#include "tools/hevsize_engine/command_line.h"

int main(int argc, char** argv) { return hevsize::tool::RunCommandLine(std::vector<std::string>(argv + 1, argv + argc)); }
