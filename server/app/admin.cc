// Copyright 2026 The hevsize Authors.
#include "server/app/admin.h"

#include <sys/stat.h>

#include <memory>
#include <sstream>
#include <utility>

#include <CLI/CLI.hpp>

#include "server/common/clock.h"
#include "server/evaluation/evaluation_cache.h"
#include "server/store/store.h"
#include "server/study/study_record.h"

namespace hevsize::server {
namespace {

// "RUNNING" of STUDY_STATE_RUNNING.
std::string ShortState(StoredStudyState state) {
  std::string name(StoredStudyStateName(state));
  if (name.starts_with("STUDY_STATE_")) name = name.substr(12);
  return name.empty() ? std::to_string(static_cast<int>(state)) : name;
}

// Tabs and newlines of a message as spaces (one study a line).
std::string OneLine(std::string s) {
  for (char& c : s) {
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

int List(Store& store, std::ostream& out, std::ostream& err) {
  out << "ID\tSTATE\tOWNER\tRUN_STARTS\tUNENDED\tCREATED\tMESSAGE\n";
  std::string token;
  do {
    auto page = store.ListStudies({.page_size = 1000, .page_token = token});
    if (!page.ok()) {
      err << "hevsize-server admin: listing the studies failed: " << page.status().ToString() << "\n";
      return 1;
    }
    for (const StoredStudy& s : page->first) {
      auto starts = store.ListRunStarts(s.id);
      if (!starts.ok()) {
        err << "hevsize-server admin: reading the run starts of " << s.id << " failed: " << starts.status().ToString()
            << "\n";
        return 1;
      }
      int unended = 0;
      for (const StoredRunStart& r : *starts) unended += r.ended_ms == 0 ? 1 : 0;
      out << s.id << "\t" << ShortState(s.state) << "\t" << (s.owner.empty() ? "-" : s.owner) << "\t"
          << starts->size() << "\t" << unended << "\t" << UtcTimeText(s.created_ms) << "\t" << OneLine(s.message)
          << "\n";
    }
    token = page->second;
  } while (!token.empty());
  return 0;
}

// Ends a QUEUED or RUNNING study in `state` with `message`.
int End(Store& store, const std::string& id, StoredStudyState state, const std::string& message, std::ostream& out,
        std::ostream& err) {
  auto row = store.GetStudy(id);
  if (!row.ok()) {
    err << "hevsize-server admin: reading study " << id << " failed: " << row.status().ToString() << "\n";
    return 1;
  }
  if (!*row) {
    err << "hevsize-server admin: study '" << id << "' does not exist (see: hevsize-server admin --db PATH list)\n";
    return 1;
  }
  StoredStudy s = **row;
  if (IsFinished(s.state)) {
    err << "hevsize-server admin: study '" << id << "' is already " << ShortState(s.state)
        << "; only QUEUED or RUNNING studies can be failed or cancelled\n";
    return 1;
  }
  s.state = state;
  s.termination = state == StoredStudyState::kCancelled ? StoredTermination::kCancelled : StoredTermination::kUnspecified;
  s.message = message;
  s.finished_ms = NowUnixMs();
  s.last_sequence += 1;
  const hevsize::v1::StudyEvent event = FinishedEvent(s, message);
  if (const Status written = store.UpdateStudy(s, StoredEvent{s.last_sequence, event.SerializeAsString()});
      !written.ok()) {
    err << "hevsize-server admin: storing study " << id << " failed: " << written.ToString() << "\n";
    return 1;
  }
  out << id << "\t" << ShortState(state) << "\t" << message << "\n";
  return 0;
}

}  // namespace

int RunAdmin(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CLI::App app("hevsize-server admin: offline maintenance of a stopped server's database", "hevsize-server admin");
  app.require_subcommand(1);
  std::string db;
  app.add_option("--db", db, "The server's SQLite database file (it must exist)")->required();
  CLI::App* list = app.add_subcommand("list", "One line per study: ID STATE OWNER RUN_STARTS UNENDED CREATED MESSAGE");
  std::string id;
  std::string reason = "failed by an operator (hevsize-server admin fail)";
  CLI::App* fail = app.add_subcommand("fail", "Mark a QUEUED or RUNNING study FAILED: no server replays it");
  fail->add_option("ID", id, "The study's id (st-...)")->required();
  fail->add_option("--reason", reason, "The study's message")->capture_default_str();
  CLI::App* cancel = app.add_subcommand("cancel", "Mark a QUEUED or RUNNING study CANCELLED: no server replays it");
  cancel->add_option("ID", id, "The study's id (st-...)")->required();
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes the arguments in reverse
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    std::ostringstream o, e2;
    app.exit(e, o, e2);
    if (e.get_exit_code() == 0) {
      out << o.str();
      return 0;
    }
    err << "hevsize-server admin: " << e.what() << "\nRun 'hevsize-server admin --help' for the commands.\n";
    return 2;
  }
  if (struct stat st; ::stat(db.c_str(), &st) != 0) {
    err << "hevsize-server admin: --db " << db << ": no such database file\n";
    return 1;
  }
  StoreOptions options;
  options.exclusive = true;
  options.read_connections = 1;
  options.legacy_upgrade = {UpgradeLegacySpecJson, UpgradeLegacyDetailJson};
  auto store = Store::Open(db, options);
  if (!store.ok()) {
    err << "hevsize-server admin: cannot open the database: " << store.status().message() << "\n";
    return 1;
  }
  if (list->parsed()) return List(**store, out, err);
  if (fail->parsed()) return End(**store, id, StoredStudyState::kFailed, reason, out, err);
  return End(**store, id, StoredStudyState::kCancelled, "cancelled by an operator (hevsize-server admin cancel)", out,
             err);
}

}  // namespace hevsize::server
