// Copyright 2026 The hevsize Authors.
#include "server/security/auth.h"

#include <grpc/grpc_security.h>
#include <openssl/crypto.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <utility>

#include "engine/common/log.h"
#include "server/common/sha256.h"

namespace hevsize::server {
namespace {

constexpr log::Logger kLog("auth");
constexpr std::string_view kService = "/hevsize.v1.SizingService/";
constexpr std::string_view kHealthPrefix = "/grpc.health.v1.Health/";

bool IsNameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '@' || c == '-';
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

Status LineError(int line, const std::string& what) {
  return InvalidArgumentError("line " + std::to_string(line) + ": " + what);
}

std::string MethodName(std::string_view method) {
  const size_t slash = method.rfind('/');
  return std::string(slash == std::string_view::npos ? method : method.substr(slash + 1));
}

}  // namespace

std::string_view RoleName(Role role) {
  switch (role) {
    case Role::kReader: return "reader";
    case Role::kSubmitter: return "submitter";
    case Role::kAdmin: return "admin";
  }
  return "reader";
}

std::optional<Role> ParseRole(std::string_view name) {
  if (name == "reader") return Role::kReader;
  if (name == "submitter") return Role::kSubmitter;
  if (name == "admin") return Role::kAdmin;
  return std::nullopt;
}

StatusOr<TokenTable> TokenTable::Parse(std::string_view text) {
  TokenTable table;
  std::map<std::string, Role> roles;
  int number = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++number;
    if (const size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::vector<std::string_view> f = SplitFields(line);
    if (f.empty()) {
      if (end == text.size()) break;
      continue;
    }
    if (f.size() != 3) {
      return LineError(number, "expected 3 fields NAME ROLE SHA256HEX, found " + std::to_string(f.size()));
    }
    TokenEntry e;
    e.line = number;
    if (f[0].size() > 64) return LineError(number, "NAME is longer than 64 characters");
    for (const char c : f[0]) {
      if (!IsNameChar(c)) return LineError(number, "NAME may hold only A-Z a-z 0-9 _ . @ -");
    }
    e.name = std::string(f[0]);
    const std::optional<Role> role = ParseRole(f[1]);
    if (!role) return LineError(number, "ROLE '" + std::string(f[1].substr(0, 32)) + "' is not reader, submitter or admin");
    e.role = *role;
    if (f[2].size() != 64) {
      return LineError(number, "SHA256HEX has " + std::to_string(f[2].size()) +
                                   " characters, not 64 (the file holds the SHA-256 of each token, not the token)");
    }
    for (size_t i = 0; i < 32; ++i) {
      const int hi = HexValue(f[2][2 * i]), lo = HexValue(f[2][2 * i + 1]);
      if (hi < 0 || lo < 0) return LineError(number, "SHA256HEX is not 64 hex digits");
      e.sha256[i] = static_cast<std::uint8_t>(hi * 16 + lo);
    }
    for (const TokenEntry& other : table.entries_) {
      if (other.sha256 == e.sha256) {
        return LineError(number, "the same hash as line " + std::to_string(other.line) + " (each token once)");
      }
    }
    if (auto it = roles.find(e.name); it != roles.end() && it->second != e.role) {
      return LineError(number, "NAME '" + e.name + "' is listed with two roles");
    }
    roles[e.name] = e.role;
    table.entries_.push_back(std::move(e));
    if (end == text.size()) break;
  }
  if (table.entries_.empty()) return InvalidArgumentError("holds no token (lines: NAME ROLE SHA256HEX)");
  return table;
}

StatusOr<TokenTable> TokenTable::Load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return InvalidArgumentError(std::string("--tokens: cannot read the file (") + std::strerror(errno) + ")");
  std::ostringstream text;
  text << in.rdbuf();
  auto table = Parse(text.str());
  if (!table.ok()) return InvalidArgumentError("--tokens: " + table.status().message());
  return table;
}

const TokenEntry* TokenTable::Find(std::string_view token) const {
  Sha256 h;
  h.Update(token);
  const std::array<std::uint8_t, Sha256::kDigestBytes> digest = h.Finish();
  const TokenEntry* found = nullptr;
  for (const TokenEntry& e : entries_) {  // every entry, no early exit
    const bool same = CRYPTO_memcmp(e.sha256.data(), digest.data(), digest.size()) == 0;
    if (same) found = &e;
  }
  return found;
}

Access RequiredAccess(std::string_view method) {
  if (method.substr(0, kHealthPrefix.size()) == kHealthPrefix) return Access::kOpen;
  if (method.substr(0, kService.size()) == kService) {
    const std::string_view m = method.substr(kService.size());
    if (m == "SubmitStudy" || m == "CancelStudy" || m == "PutCycle" || m == "EvaluateDesign") {
      return Access::kSubmitter;
    }
  }
  // The evaluator role's one method computes (docs/design/scale-out.md).
  if (method == "/hevsize.v1.EvaluatorService/EvaluateBatch") return Access::kSubmitter;
  return Access::kAnyRole;
}

AuthDecision AuthorizeCall(const TokenTable& tokens, std::string_view method,
                           const std::vector<std::string_view>& authorization) {
  AuthDecision d;
  const Access access = RequiredAccess(method);
  if (access == Access::kOpen) return d;
  auto refuse = [&](grpc::StatusCode code, std::string message) {
    d.code = code;
    d.message = std::move(message);
    d.entry = nullptr;
    return d;
  };
  if (authorization.empty()) {
    return refuse(grpc::StatusCode::UNAUTHENTICATED,
                  "missing bearer token: this server needs metadata 'authorization: Bearer TOKEN'");
  }
  if (authorization.size() > 1) {
    return refuse(grpc::StatusCode::UNAUTHENTICATED, "more than one authorization metadata entry");
  }
  const std::string_view value = authorization[0];
  constexpr std::string_view kBearer = "bearer ";
  bool bearer = value.size() > kBearer.size();
  for (size_t i = 0; bearer && i < kBearer.size(); ++i) {
    bearer = std::tolower(static_cast<unsigned char>(value[i])) == kBearer[i];
  }
  if (!bearer) return refuse(grpc::StatusCode::UNAUTHENTICATED, "authorization metadata is not 'Bearer TOKEN'");
  std::string_view token = value.substr(kBearer.size());
  while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
  const TokenEntry* e = token.empty() ? nullptr : tokens.Find(token);
  if (e == nullptr) return refuse(grpc::StatusCode::UNAUTHENTICATED, "unknown bearer token");
  if (access == Access::kSubmitter && e->role == Role::kReader) {
    return refuse(grpc::StatusCode::PERMISSION_DENIED,
                  "token '" + e->name + "' has role reader; " + MethodName(method) + " needs submitter or admin");
  }
  d.entry = e;
  return d;
}

std::optional<Caller> CallerOf(const TokenTable* tokens, const grpc::ServerContextBase& context) {
  if (tokens == nullptr) return std::nullopt;
  std::vector<std::string_view> authorization;
  for (const auto& [key, value] : context.client_metadata()) {
    if (std::string_view(key.data(), key.size()) == "authorization") authorization.emplace_back(value.data(), value.size());
  }
  // Any method of the reader class: the processor has already checked the
  // call's own method; this only resolves who the caller is.
  const AuthDecision d = AuthorizeCall(*tokens, "/hevsize.v1.SizingService/GetStudy", authorization);
  if (d.code != grpc::StatusCode::OK || d.entry == nullptr) return std::nullopt;
  return Caller{d.entry->name, d.entry->role};
}

std::string OwnerFor(const TokenTable* tokens, const grpc::ServerContextBase& context) {
  const std::optional<Caller> c = CallerOf(tokens, context);
  return c ? c->name : std::string();
}

grpc::Status CheckMayCancel(const TokenTable* tokens, const grpc::ServerContextBase& context,
                            const std::string& study_id, const std::string& owner) {
  const std::optional<Caller> c = CallerOf(tokens, context);
  if (!c || c->role == Role::kAdmin || c->name == owner) return grpc::Status::OK;
  return grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                      "study '" + study_id + "' was submitted by another token; only its owner or an admin may "
                      "cancel it");
}

namespace {

void LogRefusal(std::string_view method, const AuthDecision& d) {
  kLog.Warning("call refused", {{"method", std::string(method)},
                                {"code", StatusCodeName(static_cast<StatusCode>(d.code))},
                                {"error", d.message}});
}

}  // namespace

grpc::Status TokenAuthProcessor::Process(const InputMetadata& auth_metadata, grpc::AuthContext*, OutputMetadata*,
                                         OutputMetadata*) {
  std::string_view method;
  std::vector<std::string_view> authorization;
  for (const auto& [key, value] : auth_metadata) {
    const std::string_view k(key.data(), key.size());
    if (k == ":path") method = std::string_view(value.data(), value.size());
    if (k == "authorization") authorization.emplace_back(value.data(), value.size());
  }
  const AuthDecision d = AuthorizeCall(*tokens_, method, authorization);
  if (d.code != grpc::StatusCode::OK) {
    LogRefusal(method, d);
    return grpc::Status(d.code, d.message);
  }
  return grpc::Status::OK;  // the metadata stays: CallerOf reads it
}

namespace {

// gRPC core's C processor around AuthorizeCall, for the insecure
// credentials below. Runs inline (the check is a hash and a table scan).
struct CoreProcessorState {
  std::shared_ptr<const TokenTable> tokens;
};

std::string_view SliceView(const grpc_slice& s) {
  return std::string_view(reinterpret_cast<const char*>(GRPC_SLICE_START_PTR(s)), GRPC_SLICE_LENGTH(s));
}

void CoreProcess(void* state, grpc_auth_context*, const grpc_metadata* md, size_t num_md,
                 grpc_process_auth_metadata_done_cb cb, void* user_data) {
  const auto* st = static_cast<const CoreProcessorState*>(state);
  std::string_view method;
  std::vector<std::string_view> authorization;
  for (size_t i = 0; i < num_md; ++i) {
    const std::string_view k = SliceView(md[i].key);
    if (k == ":path") method = SliceView(md[i].value);
    if (k == "authorization") authorization.push_back(SliceView(md[i].value));
  }
  const AuthDecision d = AuthorizeCall(*st->tokens, method, authorization);
  if (d.code != grpc::StatusCode::OK) {
    LogRefusal(method, d);
    cb(user_data, nullptr, 0, nullptr, 0, static_cast<grpc_status_code>(d.code), d.message.c_str());
    return;
  }
  cb(user_data, nullptr, 0, nullptr, 0, GRPC_STATUS_OK, nullptr);  // the metadata stays: CallerOf reads it
}

void CoreDestroy(void* state) { delete static_cast<CoreProcessorState*>(state); }

class InsecureWithTokens final : public grpc::ServerCredentials {
 public:
  explicit InsecureWithTokens(std::shared_ptr<const TokenTable> tokens) : tokens_(std::move(tokens)) {}
  // The token check is built in; another processor is not supported.
  void SetAuthMetadataProcessor(const std::shared_ptr<grpc::AuthMetadataProcessor>&) override {
    kLog.Error("SetAuthMetadataProcessor on the token-checking insecure credentials is ignored");
  }

 private:
  int AddPortToServer(const std::string& addr, grpc_server* server) override {
    grpc_server_credentials* creds = grpc_insecure_server_credentials_create();
    grpc_server_credentials_set_auth_metadata_processor(
        creds, grpc_auth_metadata_processor{CoreProcess, CoreDestroy, new CoreProcessorState{tokens_}});
    const int port = grpc_server_add_http2_port(server, addr.c_str(), creds);
    grpc_server_credentials_release(creds);
    return port;
  }

  std::shared_ptr<const TokenTable> tokens_;
};

}  // namespace

std::shared_ptr<grpc::ServerCredentials> InsecureServerCredentialsWithTokens(std::shared_ptr<const TokenTable> tokens) {
  return std::make_shared<InsecureWithTokens>(std::move(tokens));
}

void AddTokenCheck(grpc::ServerCredentials& credentials, std::shared_ptr<const TokenTable> tokens) {
  credentials.SetAuthMetadataProcessor(std::make_shared<TokenAuthProcessor>(std::move(tokens)));
}

}  // namespace hevsize::server
