// Copyright 2026 The hevsize Authors.
#include "server/rpc/watch_reactor.h"

#include <grpcpp/alarm.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <optional>
#include <utility>
#include <vector>

#include "engine/common/log.h"
#include "server/rpc/rpc_status.h"
#include "server/rpc/sizing_service.h"
#include "server/study/study_record.h"

namespace hevsize::server {

namespace {

constexpr log::Logger kLog("rpc");

// One WatchStudy stream (callback API). It is driven by three kinds of
// callbacks -- OnWriteDone (gRPC), its alarm (a poll timer that the study's
// new-sequence notification cuts short) and OnCancel -- and at any moment at
// most one of "a write in flight", "the alarm armed" or "Pump() queued on the
// watch thread or running" holds, so Pump() never runs twice at once. No thread waits: between events the
// stream is only a subscription and an armed alarm.
class WatchReactor final : public grpc::ServerWriteReactor<hevsize::v1::StudyEvent> {
 public:
  // Safety net only: every stored event notifies the subscription.
  static constexpr std::chrono::milliseconds kPoll{5000};
  static constexpr int kEventsPerRead = 500;
  // A store read that fails is retried this often before the watch ends
  // with its error: a lost file refuses reads at once, and the study's
  // in-memory end (StudyManager::UnstoredEndOf) follows within about a
  // second (the file watch), which the watch then sends.
  static constexpr std::chrono::milliseconds kReadRetry{250};
  static constexpr int kReadRetries = 40;

  // `admit`: the watch-limit check (OK takes a slot that `release` gives
  // back when the call is done).
  WatchReactor(Store* store, StudyManager* manager, WatchPumpPool* pool, const hevsize::v1::WatchStudyRequest& req,
               bool throw_in, const std::function<grpc::Status()>& admit, std::function<void()> release)
      : store_(store), manager_(manager), pool_(pool), id_(req.id()), after_(req.after_sequence()) {
    grpc::Status s = CheckId(req.id(), "id");
    if (s.ok() && req.after_sequence() < 0) {
      s = Invalid("after_sequence = " + std::to_string(req.after_sequence()) + " must be >= 0");
    }
    if (s.ok() && throw_in) {
      kLog.Error("an exception escaped a handler; answered INTERNAL",
                 {{"method", "WatchStudy"}, {"exception", "HEVSIZE_TEST_THROW_IN: a test asked WatchStudy to throw"}});
      s = grpc::Status(grpc::StatusCode::INTERNAL,
                       "internal error in WatchStudy; the server logged it and keeps serving");
    }
    if (s.ok()) {
      s = admit();
      if (s.ok()) release_ = std::move(release);
    }
    if (!s.ok()) {
      FinishOnce(s);
      return;
    }
    subscription_ = manager_->Subscribe(id_, [this](std::int64_t sequence) { OnSequence(sequence); });
    SchedulePump();
  }

  void OnWriteDone(bool ok) override {
    if (!ok) {  // the client went away
      FinishOnce(grpc::Status::OK);
      return;
    }
    after_ = pending_[next_].sequence;
    ++next_;
    pool_->Post([this] { WriteNext(); });  // the parse and the next write on the watch thread
  }

  void OnCancel() override {
    bool cancel_alarm = false;
    {
      MutexLock lock(&mu_);
      cancelled_ = true;
      cancel_alarm = armed_;
    }
    if (cancel_alarm) alarm_.Cancel();  // OnAlarm finishes the call
  }

  void OnDone() override {
    if (subscription_ != 0) manager_->Unsubscribe(subscription_);  // no OnSequence after this
    if (release_) release_();
    delete this;
  }

 private:
  // From the manager, under its lock: wake the stream if it waits.
  void OnSequence(std::int64_t /*sequence: -1 at shutdown*/) {
    bool cancel_alarm = false;
    {
      MutexLock lock(&mu_);
      woken_ = true;
      cancel_alarm = armed_;
    }
    if (cancel_alarm) alarm_.Cancel();
  }

  // Arms the alarm for another read after a failed one; false once
  // kReadRetries failed in a row (or the watch is cancelled).
  bool RetryRead() {
    if (++read_failures_ > kReadRetries) return false;
    MutexLock lock(&mu_);
    if (cancelled_) return false;
    armed_ = true;
    alarm_.Set(std::chrono::system_clock::now() + kReadRetry, [this](bool) { OnAlarm(); });
    return true;
  }

  void OnAlarm() {
    {
      MutexLock lock(&mu_);
      armed_ = false;
    }
    SchedulePump();
  }

  void SchedulePump() {
    pool_->Post([this] { Pump(); });
  }

  // Reads the study and the events after after_; writes them, finishes, or
  // arms the alarm.
  void Pump() {
    try {
      PumpOrThrow();
    } catch (const std::exception& e) {
      kLog.Error("an exception escaped a handler; answered INTERNAL", {{"method", "WatchStudy"}, {"exception", e.what()}});
      FinishOnce(grpc::Status(grpc::StatusCode::INTERNAL,
                              "internal error in WatchStudy; the server logged it and keeps serving"));
    }
  }

  void PumpOrThrow() {
    while (true) {
      {
        MutexLock lock(&mu_);
        if (cancelled_) break;
        woken_ = false;
      }
      // The row first: finished, and no event after after_ read after it,
      // ends the stream.
      // A lost file may refuse reads (SQLite's disk I/O errors): a study
      // that ended FAILED with it still gets its in-memory final event.
      const auto lost_end = [this]() -> bool {
        auto end = manager_->UnstoredEndOf(id_);
        if (!end) return false;
        if (after_ >= end->finished.sequence) {
          FinishOnce(grpc::Status::OK);
        } else {
          pending_ = {std::move(end->finished)};
          next_ = 0;
          WriteNext();
        }
        return true;
      };
      auto row = store_->GetStudy(id_);
      if (!row.ok()) return lost_end() || RetryRead() ? void() : FinishOnce(ToGrpc(row.status()));
      if (!*row) return FinishOnce(StudyNotFound(id_));
      const bool finished = IsFinished((*row)->state);
      auto events = store_->ListEvents(id_, after_, kEventsPerRead);
      if (!events.ok()) return lost_end() || RetryRead() ? void() : FinishOnce(ToGrpc(events.status()));
      read_failures_ = 0;
      if (!events->empty()) {
        pending_ = std::move(*events);
        next_ = 0;
        return WriteNext();
      }
      if (finished && after_ >= (*row)->last_sequence) return FinishOnce(grpc::Status::OK);
      // Ended FAILED while its store was gone: the final event is in memory.
      if (!finished && lost_end()) return;
      if (manager_->shutting_down()) {
        return FinishOnce(grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down"));
      }
      MutexLock lock(&mu_);
      if (woken_ || cancelled_) continue;  // a notification came while reading
      armed_ = true;
      // The alarm's function runs on gRPC's executor, never inside Set().
      alarm_.Set(std::chrono::system_clock::now() + kPoll, [this](bool) { OnAlarm(); });
      return;
    }
    FinishOnce(grpc::Status(grpc::StatusCode::CANCELLED, "the client cancelled the watch"));
  }

  void WriteNext() {
    if (next_ >= pending_.size()) return SchedulePump();
    {
      MutexLock lock(&mu_);
      if (cancelled_) {
        return FinishOnce(grpc::Status(grpc::StatusCode::CANCELLED, "the client cancelled the watch"));
      }
    }
    if (!event_.ParseFromString(pending_[next_].payload)) {
      return FinishOnce(grpc::Status(grpc::StatusCode::DATA_LOSS,
                                     "event " + std::to_string(pending_[next_].sequence) + " is damaged"));
    }
    // (No buffer hint: a hinted write can stay held back until a later one,
    // and a resumed watch then saw nothing; WatchAcrossRestart caught it.)
    StartWrite(&event_);
  }

  void FinishOnce(const grpc::Status& s) {
    if (finished_) return;
    finished_ = true;
    Finish(ClientMessage("WatchStudy", s));
  }

  Store* const store_;
  StudyManager* const manager_;
  WatchPumpPool* const pool_;
  const std::string id_;
  std::int64_t after_;
  std::int64_t subscription_ = 0;
  std::function<void()> release_;     // set when a watch slot was taken
  std::vector<StoredEvent> pending_;  // read, not yet all written
  std::size_t next_ = 0;
  hevsize::v1::StudyEvent event_;     // the write in flight
  bool finished_ = false;             // Finish() called (by the one active path)
  int read_failures_ = 0;             // store reads failed in a row (the one active path)
  grpc::Alarm alarm_;

  Mutex mu_;
  bool armed_ ABSL_GUARDED_BY(mu_) = false;
  bool woken_ ABSL_GUARDED_BY(mu_) = false;
  bool cancelled_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace

grpc::ServerWriteReactor<hevsize::v1::StudyEvent>* NewWatchReactor(Store* store, StudyManager* manager,
                                                                   WatchPumpPool* pool,
                                                                   const hevsize::v1::WatchStudyRequest& req,
                                                                   bool throw_in,
                                                                   const std::function<grpc::Status()>& admit,
                                                                   std::function<void()> release) {
  return new WatchReactor(store, manager, pool, req, throw_in, admit, std::move(release));
}

std::string WatchCaller(const TokenTable* tokens, const grpc::ServerContextBase& context) {
  if (const std::optional<Caller> c = CallerOf(tokens, context)) return "token:" + c->name;
  std::string peer = context.peer();
  if (const std::size_t colon = peer.rfind(':'); colon != std::string::npos && colon > peer.find(':')) {
    peer.resize(colon);
  }
  return "peer:" + peer;
}

}  // namespace hevsize::server
