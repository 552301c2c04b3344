// Copyright 2026 The hevsize Authors.
//
// hevsize-server's life: the log settings, then either the health probe
// (--probe) or one role (server/app/coordinator.h, server/app/evaluator.h)
// that runs until SIGTERM or SIGINT and shuts down gracefully.
//
// Logs are structured lines on stderr (engine/common/log.h: logfmt "ts=...
// level=... component=... msg=..." or one JSON object per line).
#ifndef HEVSIZE_SERVER_APP_RUN_H_
#define HEVSIZE_SERVER_APP_RUN_H_

#include "server/app/server_config.h"

namespace hevsize::server {

// Runs a validated `config` and returns the process's exit code: 0 after a
// graceful shutdown (or a SERVING probe), 1 when the role cannot start (the
// reason logged) or the probed server is not SERVING. Blocks SIGTERM and
// SIGINT in every thread and waits for one of them: call it before any other
// thread is started.
int RunServer(const ServerConfig& config);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_APP_RUN_H_
