// Copyright 2026 The hevsize Authors.
//
// server/rpc/watch_reactor.h: the watch thread (WatchPumpPool), the caller a
// watch limit counts against (WatchCaller) and the WatchStudy reactor in
// process: a service whose WatchStudy is NewWatchReactor over a temporary
// store, on a loopback port. The limits and the streams of a running study
// are tested over the real server in sizing_service_test.cc.
#include "server/rpc/watch_reactor.h"

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/design/study_spec.h"
#include "engine/powertrain/model_parameters.h"
#include "hevsize/v1/sizing_service.grpc.pb.h"
#include "server/evaluation/cycle_registry.h"
#include "server/evaluation/evaluation_cache.h"
#include "server/rpc/sizing_service.h"
#include "server/study/study_record.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;
namespace v1 = hevsize::v1;

constexpr char kHelloHash[] = "2cf24dba5fb0a30e26e83b2ac5b9e29e1b161e5c1fa7425e73043362938b9824";  // sha256("hello")

// ---- WatchPumpPool ----

TEST(WatchPumpPool, RunsTheTasksInOrderOnItsOwnThread) {
  std::vector<int> order;
  std::atomic<int> done{0};
  std::thread::id ran_on;
  {
    WatchPumpPool pool;
    for (int i = 0; i < 100; ++i) {
      pool.Post([&, i] {
        order.push_back(i);  // one thread: no lock needed
        ran_on = std::this_thread::get_id();
        ++done;
      });
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (done.load() < 100 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  ASSERT_EQ(order.size(), 100u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(order[static_cast<size_t>(i)], i);
  EXPECT_NE(ran_on, std::this_thread::get_id());
}

TEST(WatchPumpPool, DestructionRunsWhatIsQueuedThenStops) {
  int ran = 0;
  {
    WatchPumpPool pool;
    pool.Post([] { std::this_thread::sleep_for(std::chrono::milliseconds(50)); });  // the rest queue behind it
    for (int i = 0; i < 10; ++i) pool.Post([&] { ++ran; });
  }
  EXPECT_EQ(ran, 10);
}

// ---- the reactor and WatchCaller, in process ----

// WatchStudy only: NewWatchReactor with a counting `admit` and `release`.
class WatchOnlyService final
    : public v1::SizingService::WithCallbackMethod_WatchStudy<v1::SizingService::Service> {
 public:
  WatchOnlyService(Store* store, StudyManager* manager, WatchPumpPool* pool, const TokenTable* tokens)
      : store_(store), manager_(manager), pool_(pool), tokens_(tokens) {}

  grpc::ServerWriteReactor<v1::StudyEvent>* WatchStudy(grpc::CallbackServerContext* context,
                                                       const v1::WatchStudyRequest* req) override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      callers_.push_back(WatchCaller(tokens_, *context));
    }
    return NewWatchReactor(
        store_, manager_, pool_, *req, throw_in_,
        [this] {
          ++admitted_;
          return admit_;
        },
        [this] { ++released_; });
  }

  grpc::Status admit_ = grpc::Status::OK;  // set before the calls
  bool throw_in_ = false;
  std::atomic<int> admitted_{0};
  std::atomic<int> released_{0};

  std::vector<std::string> callers() {
    std::lock_guard<std::mutex> lock(mu_);
    return callers_;
  }

 private:
  Store* const store_;
  StudyManager* const manager_;
  WatchPumpPool* const pool_;
  const TokenTable* const tokens_;
  std::mutex mu_;
  std::vector<std::string> callers_;
};

struct Watched {
  std::vector<std::int64_t> sequences;
  grpc::Status status;
};

class WatchReactorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    auto store = Store::Open(dir_ + "/db.sqlite");
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    store_ = std::move(store).value();
    cache_ = std::make_unique<EvaluationCache>(store_.get(), 1);
    auto cycles = CycleRegistry::Create(store_.get(), "", engine::DefaultModel().time_step_s);
    ASSERT_TRUE(cycles.ok()) << cycles.status().ToString();
    cycles_ = std::move(cycles).value();
    manager_ = std::make_unique<StudyManager>(store_.get(), cache_.get(), cycles_.get(), StudyManagerOptions{});
    auto tokens = TokenTable::Parse(std::string("alice reader ") + kHelloHash + "\n");
    ASSERT_TRUE(tokens.ok()) << tokens.status().ToString();
    tokens_ = std::make_unique<TokenTable>(*std::move(tokens));
  }

  // The watch thread is joined after the server's shutdown and before the
  // server is destroyed: the reactor's last Finish() on that thread reads the
  // server, and the join makes the order visible to ThreadSanitizer (gRPC's
  // own hand-off is in its uninstrumented library).
  void TearDown() override {
    if (server_) server_->Shutdown();
    pool_.reset();
  }

  // Starts the service (with the token table when `with_tokens`).
  void Start(bool with_tokens) {
    pool_ = std::make_unique<WatchPumpPool>();
    service_ = std::make_unique<WatchOnlyService>(store_.get(), manager_.get(), pool_.get(),
                                                  with_tokens ? tokens_.get() : nullptr);
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    stub_ = v1::SizingService::NewStub(
        grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  }

  // A finished study `id` with events 1 .. n.
  void StoreFinishedStudy(const std::string& id, int n) {
    StoredStudy study;
    study.id = id;
    study.spec = SerializeSpec(engine::StudySpec{});
    study.state = StoredStudyState::kRunning;
    study.created_ms = 1;
    ASSERT_TRUE(store_->InsertStudy(study).ok());
    for (int k = 1; k <= n; ++k) {
      v1::StudyEvent event;
      event.set_sequence(k);
      event.set_type(k == n ? v1::StudyEvent::TYPE_FINISHED : v1::StudyEvent::TYPE_PHASE);
      study.last_sequence = k;
      if (k == n) study.state = StoredStudyState::kSucceeded;
      ASSERT_TRUE(store_->UpdateStudy(study, StoredEvent{k, event.SerializeAsString()}).ok());
    }
  }

  Watched Watch(const std::string& id, std::int64_t after, const std::string& token = "") {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    if (!token.empty()) context.AddMetadata("authorization", "Bearer " + token);
    v1::WatchStudyRequest req;
    req.set_id(id);
    req.set_after_sequence(after);
    Watched w;
    std::unique_ptr<grpc::ClientReader<v1::StudyEvent>> reader = stub_->WatchStudy(&context, req);
    v1::StudyEvent event;
    while (reader->Read(&event)) w.sequences.push_back(event.sequence());
    w.status = reader->Finish();
    return w;
  }

  // Waits (<= 10 s) until every admitted call gave its slot back.
  bool AllReleased() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (service_->released_.load() != service_->admitted_.load()) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return true;
  }

  std::string dir_;
  std::unique_ptr<Store> store_;
  std::unique_ptr<EvaluationCache> cache_;
  std::unique_ptr<CycleRegistry> cycles_;
  std::unique_ptr<StudyManager> manager_;
  std::unique_ptr<TokenTable> tokens_;
  std::unique_ptr<WatchPumpPool> pool_;
  std::unique_ptr<WatchOnlyService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<v1::SizingService::Stub> stub_;
};

TEST_F(WatchReactorTest, AFinishedStudysEventsAfterTheSequenceThenOk) {
  StoreFinishedStudy("st-done", 3);
  Start(/*with_tokens=*/false);
  const Watched all = Watch("st-done", 0);
  EXPECT_TRUE(all.status.ok()) << all.status.error_message();
  EXPECT_THAT(all.sequences, ElementsAre(1, 2, 3));
  const Watched rest = Watch("st-done", 1);
  EXPECT_TRUE(rest.status.ok()) << rest.status.error_message();
  EXPECT_THAT(rest.sequences, ElementsAre(2, 3));
  const Watched none = Watch("st-done", 3);
  EXPECT_TRUE(none.status.ok()) << none.status.error_message();
  EXPECT_TRUE(none.sequences.empty());
  EXPECT_EQ(service_->admitted_.load(), 3);
  EXPECT_TRUE(AllReleased());
}

TEST_F(WatchReactorTest, AnUnknownStudyIsNotFoundAndGivesItsSlotBack) {
  Start(/*with_tokens=*/false);
  const Watched w = Watch("st-missing", 0);
  EXPECT_EQ(w.status.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_THAT(w.status.error_message(), HasSubstr("study 'st-missing' does not exist"));
  EXPECT_EQ(service_->admitted_.load(), 1);
  EXPECT_TRUE(AllReleased());
}

TEST_F(WatchReactorTest, BadRequestsAreRefusedBeforeTheLimitCheck) {
  Start(/*with_tokens=*/false);
  const Watched empty = Watch("", 0);
  EXPECT_EQ(empty.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(empty.status.error_message(), HasSubstr("id is empty"));
  const Watched negative = Watch("st-1", -1);
  EXPECT_EQ(negative.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(negative.status.error_message(), HasSubstr("after_sequence = -1 must be >= 0"));
  const Watched long_id = Watch(std::string(kMaxIdBytes + 1, 'x'), 0);
  EXPECT_EQ(long_id.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(long_id.status.error_message(), Not(HasSubstr("xxxx")));
  service_->throw_in_ = true;
  const Watched thrown = Watch("st-1", 0);
  EXPECT_EQ(thrown.status.error_code(), grpc::StatusCode::INTERNAL);
  EXPECT_THAT(thrown.status.error_message(), HasSubstr("internal error in WatchStudy"));
  EXPECT_EQ(service_->admitted_.load(), 0);
  EXPECT_EQ(service_->released_.load(), 0);
}

TEST_F(WatchReactorTest, ARefusedSlotFinishesWithTheLimitsStatusAndIsNotReleased) {
  StoreFinishedStudy("st-done", 2);
  Start(/*with_tokens=*/false);
  service_->admit_ = grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED, "the limit --max-watch-streams = 1");
  const Watched w = Watch("st-done", 0);
  EXPECT_EQ(w.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(w.status.error_message(), HasSubstr("--max-watch-streams"));
  EXPECT_TRUE(w.sequences.empty());
  EXPECT_EQ(service_->admitted_.load(), 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(service_->released_.load(), 0);
}

TEST_F(WatchReactorTest, WatchCallerWithoutTokensIsThePeerWithoutItsPort) {
  StoreFinishedStudy("st-done", 1);
  Start(/*with_tokens=*/false);
  EXPECT_TRUE(Watch("st-done", 0).status.ok());
  EXPECT_TRUE(Watch("st-done", 0, "hello").status.ok());  // no table: a token does not name the caller
  EXPECT_THAT(service_->callers(), ElementsAre("peer:ipv4:127.0.0.1", "peer:ipv4:127.0.0.1"));
}

TEST_F(WatchReactorTest, WatchCallerUnderTokensIsTheTokensName) {
  StoreFinishedStudy("st-done", 1);
  Start(/*with_tokens=*/true);
  EXPECT_TRUE(Watch("st-done", 0, "hello").status.ok());
  EXPECT_TRUE(Watch("st-done", 0, "unknown").status.ok());  // not in the table: the peer
  EXPECT_THAT(service_->callers(), ElementsAre("token:alice", "peer:ipv4:127.0.0.1"));
}

}  // namespace
}  // namespace hevsize::server
