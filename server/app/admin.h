// Copyright 2026 The hevsize Authors.
//
// hevsize-server admin: offline maintenance of a server's database, without
// starting the service (the recovery procedure:
// docs/operations/backup-and-recovery.md#a-study-that-crashes-the-server).
//
//   hevsize-server admin --db PATH list
//       one line per study, newest first, tab-separated: ID STATE OWNER
//       RUN_STARTS UNENDED CREATED MESSAGE (RUN_STARTS: starts of its run;
//       UNENDED: those the server did not survive; CREATED: UTC)
//   hevsize-server admin --db PATH fail ID [--reason TEXT]
//       a QUEUED or RUNNING study becomes FAILED with TEXT (default "failed
//       by an operator (hevsize-server admin fail)") and its TYPE_FINISHED
//       event, so no server replays it
//   hevsize-server admin --db PATH cancel ID
//       the same, CANCELLED ("cancelled by an operator ...")
//
// It goes through the store (Store::Open with StoreOptions::exclusive): it
// refuses a database that a running server holds (exit 1, "... is in use by
// another process"), and a server does not start on a database that admin
// holds. An older database is migrated, as a server start would.
//
// Exit codes: 0 done; 1 the database cannot be opened or is held, an unknown
// id, or a study that is already finished; 2 bad usage (the line names the
// flag or argument).
//
// Thread safety: call from one thread.
#ifndef HEVSIZE_SERVER_APP_ADMIN_H_
#define HEVSIZE_SERVER_APP_ADMIN_H_

#include <ostream>
#include <string>
#include <vector>

namespace hevsize::server {

// Runs `args` (the words after "admin"); prints results to `out`, errors to
// `err`; returns the exit code.
int RunAdmin(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_APP_ADMIN_H_
