// Copyright 2026 The hevsize Authors.
//
// The study commands of `hevsize` (submit, status, list, watch, cancel;
// Session, client/session.h) and their local inputs (client/commands.h).
#include <array>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>

#include "api/convert.h"
#include "api/proto_json.h"
#include "client/commands.h"
#include "client/render.h"
#include "client/session.h"
#include "client/watch.h"
#include "engine/common/format.h"
#include "engine/common/json.h"

namespace hevsize::client {

namespace v1 = hevsize::v1;

namespace {

constexpr int kMaxRequestIdChars = 128;  // SubmitStudyRequest.request_id

}  // namespace

// ---------------------------------------------------------------------------
// Inputs

StatusOr<v1::StudyState> ParseStudyState(std::string_view text) {
  const std::string t = Lower(text);
  if (t == "queued") return v1::STUDY_STATE_QUEUED;
  if (t == "running") return v1::STUDY_STATE_RUNNING;
  if (t == "succeeded") return v1::STUDY_STATE_SUCCEEDED;
  if (t == "failed") return v1::STUDY_STATE_FAILED;
  if (t == "cancelled") return v1::STUDY_STATE_CANCELLED;
  return InvalidArgumentError("--state = '" + std::string(text) +
                              "' is not one of queued, running, succeeded, failed, cancelled");
}

std::string GenerateRequestId() {
  std::array<unsigned char, 16> bytes{};
  bool ok = false;
  if (std::FILE* f = std::fopen("/dev/urandom", "rb"); f != nullptr) {
    ok = std::fread(bytes.data(), 1, bytes.size(), f) == bytes.size();
    std::fclose(f);
  }
  if (!ok) {
    std::random_device rd;
    for (unsigned char& b : bytes) b = static_cast<unsigned char>(rd());
  }
  bytes[6] = static_cast<unsigned char>((bytes[6] & 0x0f) | 0x40);  // version 4
  bytes[8] = static_cast<unsigned char>((bytes[8] & 0x3f) | 0x80);  // RFC 4122 variant
  static const char kHex[] = "0123456789abcdef";
  std::string out;
  for (size_t i = 0; i < bytes.size(); ++i) {
    if (i == 4 || i == 6 || i == 8 || i == 10) out += '-';
    out += kHex[bytes[i] >> 4];
    out += kHex[bytes[i] & 0xf];
  }
  return out;
}

Status CheckSpecForService(const v1::StudySpec& spec, std::string_view source) {
  const std::string src(source);
  for (int i = 0; i < spec.cycles_size(); ++i) {
    const std::string& c = spec.cycles(i).name();
    if (!api::ValidateCycleName(c, "cycle").ok()) {
      return InvalidArgumentError(src + ": cycles[" + std::to_string(i) + "].name = '" + c +
                                  "' is not a stored cycle name ([a-z0-9_-]{1,64}); upload the file first "
                                  "(hevsize upload-cycle " +
                                  c + ") and refer to it as \"" + DeriveCycleName(c) + "\"");
    }
  }
  return OkStatus();
}

StatusOr<v1::StudySpec> ReadSpecForService(std::string_view text, std::string_view source) {
  HEVSIZE_ASSIGN_OR_RETURN(v1::StudySpec spec, api::StudySpecFromJsonText(text, source));
  HEVSIZE_RETURN_IF_ERROR(CheckSpecForService(spec, source));
  const StatusOr<engine::StudySpec> checked = api::StudySpecFromProto(spec);
  if (!checked.ok()) {
    const std::string& m = checked.status().message();
    const std::string src(source);
    return InvalidArgumentError(m.rfind(src, 0) == 0 ? m : src + ": " + m);
  }
  return spec;
}

StatusOr<SubmitDocument> ReadSubmitDocument(std::string_view text, std::string_view source) {
  SubmitDocument doc;
  // A document with a top-level "spec" is a Study (or a SubmitStudyRequest,
  // whose fields are a subset of the Study's); anything else is a spec.
  const StatusOr<Json> json = ParseJson(text, source);
  const bool wrapped = json.ok() && json->is_object() && json->Find("spec") != nullptr;
  if (!wrapped) {
    HEVSIZE_ASSIGN_OR_RETURN(doc.spec, ReadSpecForService(text, source));
    return doc;
  }
  v1::Study study;
  HEVSIZE_RETURN_IF_ERROR(api::MessageFromJsonText(text, source, &study));
  const std::string spec_source = std::string(source) + ": spec";
  HEVSIZE_ASSIGN_OR_RETURN(doc.spec, ReadSpecForService(api::MessageToJsonText(study.spec()), spec_source));
  doc.request_id = study.request_id();
  return doc;
}

// ---------------------------------------------------------------------------
// Running

int Session::Submit() {
  const std::string& path = Arg(0);
  auto text = ReadFile(path, kMaxDesignsFileBytes, "submit");
  if (!text.ok()) return BadInput(text.status());
  auto doc = ReadSubmitDocument(*text, path);
  if (!doc.ok()) return BadInput(doc.status());

  v1::SubmitStudyRequest request;
  request.set_request_id(inv_.request_id             ? *inv_.request_id
                         : !doc->request_id.empty() ? doc->request_id
                                                    : GenerateRequestId());
  if (request.request_id().empty() || request.request_id().size() > kMaxRequestIdChars) {
    return BadInput(InvalidArgumentError("--request-id must have 1 to " + std::to_string(kMaxRequestIdChars) +
                                         " characters"));
  }
  *request.mutable_spec() = std::move(doc->spec);
  v1::Study study;
  if (grpc::Status s = Call(&v1::SizingService::StubInterface::SubmitStudy, request, &study); !s.ok()) {
    return Fail(s);
  }
  if (inv_.watch) {
    if (!inv_.json) out_ << study.id() << "\n" << std::flush;
    return Watch(study.id());
  }
  if (inv_.json) {
    PrintJson(study);
  } else {
    out_ << study.id() << "\n";
  }
  return kExitOk;
}

int Session::StatusCommand() {
  v1::GetStudyRequest request;
  request.set_id(Arg(0));
  v1::Study study;
  if (grpc::Status s = Call(&v1::SizingService::StubInterface::GetStudy, request, &study); !s.ok()) return Fail(s);
  if (inv_.json) {
    PrintJson(study);
  } else {
    out_ << StudyStatusText(study);
  }
  return kExitOk;
}

int Session::List() {
  v1::ListStudiesRequest request;
  if (inv_.state) {
    auto state = ParseStudyState(*inv_.state);
    if (!state.ok()) return BadInput(state.status());
    request.set_state(*state);
  }
  request.set_page_size(inv_.page_size);
  request.set_page_token(inv_.page_token);
  request.set_owner(inv_.owner);
  const bool all = inv_.all;
  v1::ListStudiesResponse combined;
  while (true) {
    v1::ListStudiesResponse page;
    if (grpc::Status s = Call(&v1::SizingService::StubInterface::ListStudies, request, &page); !s.ok()) {
      return Fail(s);
    }
    for (v1::Study& st : *page.mutable_studies()) *combined.add_studies() = std::move(st);
    combined.set_next_page_token(page.next_page_token());
    if (!all || page.next_page_token().empty()) break;
    if (page.next_page_token() == request.page_token()) {
      return Fail(grpc::Status(grpc::StatusCode::INTERNAL, "the server returned the same page token twice"));
    }
    request.set_page_token(page.next_page_token());
  }
  if (inv_.json) {
    PrintJson(combined);
    return kExitOk;
  }
  out_ << StudiesTable({combined.studies().begin(), combined.studies().end()});
  if (!combined.next_page_token().empty()) {
    err_ << "hevsize: more studies: --all, or --page-token " << combined.next_page_token() << "\n";
  }
  return kExitOk;
}

int Session::Watch(const std::string& id) {
  ProgressPrinter printer(err_, tty_);
  const WatchAttempt attempt = StreamAttempt(caller_.stub(), id);
  const WatchReconnectNotice notice = [&](const grpc::Status& why, int64_t after, double wait_s) {
    printer.Note(FormatRpcError(why) + "; reconnecting after event " + std::to_string(after) + " in " +
                 FixedDouble(wait_s, 1) + " s");
  };
  const WatchOutcome o = RunWatchLoop(
      attempt, WatchPolicy{}, [&](const v1::StudyEvent& ev) { printer.Event(ev); }, MonotonicSeconds, SleepSeconds,
      notice);
  printer.EndLine();
  if (!o.finished) {
    if (o.gave_up) {
      err_ << FormatRpcError(o.error) << " [server " << inv_.server << "; no new event for "
           << FixedDouble(WatchPolicy{}.give_up_s, 0) << " s, giving up]\n";
      return kExitUnreachable;
    }
    caller_.set_tries(o.attempts);
    return Fail(o.error);
  }
  v1::GetStudyRequest request;
  request.set_id(id);
  v1::Study study;
  if (grpc::Status s = Call(&v1::SizingService::StubInterface::GetStudy, request, &study); !s.ok()) return Fail(s);
  if (inv_.json) {
    PrintJson(study);
  } else {
    out_ << StudyStatusText(study);
  }
  const v1::StudyState final_state = IsFinished(study.state()) ? study.state() : o.state;
  return final_state == v1::STUDY_STATE_SUCCEEDED ? kExitOk : kExitStudyFailed;
}

int Session::Cancel() {
  v1::CancelStudyRequest request;
  request.set_id(Arg(0));
  v1::Study study;
  if (grpc::Status s = Call(&v1::SizingService::StubInterface::CancelStudy, request, &study); !s.ok()) {
    return Fail(s);
  }
  if (inv_.json) {
    PrintJson(study);
  } else {
    out_ << study.id() << " " << StateName(study.state()) << "\n";
  }
  return kExitOk;
}

}  // namespace hevsize::client
