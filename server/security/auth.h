// Copyright 2026 The hevsize Authors.
//
// Bearer tokens and roles of hevsize-server (--tokens FILE;
// docs/operations/security.md).
//
// The token file: one token a line, `NAME ROLE SHA256HEX` separated by
// spaces or tabs; `#` starts a comment (to the end of the line); blank lines
// are skipped.
//   NAME       [A-Za-z0-9_.@-]{1,64}: who the token is; studies record it as
//              their owner. Two tokens may share a NAME (rotation: both act
//              as the same owner) only with the same ROLE.
//   ROLE       reader | submitter | admin
//   SHA256HEX  64 hex digits: the SHA-256 of the token (never the token).
//              The token itself: printable ASCII without spaces, at most
//              4096 characters (the client's limit); make it random and
//              long, e.g. `openssl rand -hex 32`; its hash:
//              `printf %s "$TOKEN" | sha256sum`.
// A bad line is a start-up error naming its line number (never the file's
// path or contents).
//
// A call carries `authorization: Bearer TOKEN` metadata. The server hashes
// the token and compares it with every entry in constant time
// (CRYPTO_memcmp, no early exit). Decisions (AuthorizeCall):
//   grpc.health.v1.Health/*                      open (probes need no token)
//   no authorization metadata                    UNAUTHENTICATED
//   not "Bearer TOKEN", or an unknown token      UNAUTHENTICATED
//   SubmitStudy, CancelStudy, PutCycle,
//   EvaluateDesign (computes and stores),
//   EvaluatorService/EvaluateBatch (computes)    submitter or admin, else PERMISSION_DENIED
//   every other method, reflection included      any role
// CancelStudy of another token's study is refused in the service
// (CheckMayCancel): only the owner NAME or an admin may cancel.
//
// The check runs in gRPC's server auth filter (an AuthMetadataProcessor)
// before the call reaches the service; a refused call never runs a handler.
// The service learns the caller of an accepted call from the same metadata
// (CallerOf hashes the token again against the server's table, which the
// service and the dashboard are given at construction): gRPC 1.51's processor sees the connection's
// AuthContext, shared by every call on it, so a property set there would
// name the connection's first caller, not this call's. No token, hash or
// path appears in any message or log line.
//
// Thread safety: a TokenTable is immutable after Parse and safe to share;
// the processors and credentials are safe for concurrent calls.
#ifndef HEVSIZE_SERVER_SECURITY_AUTH_H_
#define HEVSIZE_SERVER_SECURITY_AUTH_H_

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <grpcpp/security/auth_metadata_processor.h>
#include <grpcpp/security/server_credentials.h>

#include "engine/common/status.h"

namespace hevsize::server {

enum class Role { kReader = 0, kSubmitter = 1, kAdmin = 2 };

// "reader", "submitter", "admin".
std::string_view RoleName(Role role);
std::optional<Role> ParseRole(std::string_view name);

struct TokenEntry {
  std::string name;
  Role role = Role::kReader;
  std::array<std::uint8_t, 32> sha256{};  // of the token
  int line = 0;                           // in the file, from 1
};

class TokenTable {
 public:
  // Parses the file's text. INVALID_ARGUMENT "line N: ..." for a malformed
  // line, an unknown role, a hash that is not 64 hex digits, a duplicate hash
  // or a NAME listed with two roles; "holds no token" for a file without
  // entries.
  static StatusOr<TokenTable> Parse(std::string_view text);
  // Reads and parses `path`. Errors are prefixed "--tokens: " and never name
  // the path.
  static StatusOr<TokenTable> Load(const std::string& path);

  // The entry of `token` (its SHA-256 compared with every entry in constant
  // time), or nullptr.
  const TokenEntry* Find(std::string_view token) const;

  const std::vector<TokenEntry>& entries() const { return entries_; }

 private:
  std::vector<TokenEntry> entries_;
};

// What a method needs (see the table above); `method` is the gRPC path,
// "/hevsize.v1.SizingService/SubmitStudy".
enum class Access { kOpen, kAnyRole, kSubmitter };
Access RequiredAccess(std::string_view method);

struct AuthDecision {
  grpc::StatusCode code = grpc::StatusCode::OK;
  std::string message;                 // empty when OK; never quotes the token
  const TokenEntry* entry = nullptr;   // the caller, when a token was checked and OK
};

// The decision for a call of `method` with these `authorization` metadata
// values (usually zero or one).
AuthDecision AuthorizeCall(const TokenTable& tokens, std::string_view method,
                           const std::vector<std::string_view>& authorization);

struct Caller {
  std::string name;
  Role role = Role::kReader;
};

// The caller of a call accepted under --tokens: its authorization metadata
// resolved with `tokens`, the server's table (not owned; null without
// --tokens). nullopt when `tokens` is null or the call carries no known
// token (open methods).
std::optional<Caller> CallerOf(const TokenTable* tokens, const grpc::ServerContextBase& context);

// The owner recorded for a study that `context`'s caller submits: its token
// NAME, or "" without tokens.
std::string OwnerFor(const TokenTable* tokens, const grpc::ServerContextBase& context);

// OK when the caller may cancel a study owned by `owner`: no tokens, an
// admin, or the owner itself; else PERMISSION_DENIED.
grpc::Status CheckMayCancel(const TokenTable* tokens, const grpc::ServerContextBase& context,
                            const std::string& study_id, const std::string& owner);

// The processor for secure credentials (TlsServerCredentials). Non-blocking:
// it runs inline in gRPC's auth filter.
class TokenAuthProcessor final : public grpc::AuthMetadataProcessor {
 public:
  explicit TokenAuthProcessor(std::shared_ptr<const TokenTable> tokens) : tokens_(std::move(tokens)) {}
  bool IsBlocking() const override { return false; }
  grpc::Status Process(const InputMetadata& auth_metadata, grpc::AuthContext* context,
                       OutputMetadata* consumed_auth_metadata, OutputMetadata* response_metadata) override;

 private:
  std::shared_ptr<const TokenTable> tokens_;
};

// Plaintext server credentials that run the same token check
// (grpc::InsecureServerCredentials() takes no AuthMetadataProcessor, so this
// binds the port with gRPC core's insecure credentials and its C processor).
std::shared_ptr<grpc::ServerCredentials> InsecureServerCredentialsWithTokens(std::shared_ptr<const TokenTable> tokens);

// Adds the token check to `credentials` (secure ones, e.g. TLS).
void AddTokenCheck(grpc::ServerCredentials& credentials, std::shared_ptr<const TokenTable> tokens);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_SECURITY_AUTH_H_
