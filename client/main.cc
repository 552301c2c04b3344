// Copyright 2026 The hevsize Authors.
//
// hevsize: the command-line client of the sizing service (commands.h;
// `hevsize --help` prints the usage and the exit codes).
#include "client/commands.h"

int main(int argc, char** argv) { return hevsize::client::Main(argc, argv); }
