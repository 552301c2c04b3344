// Copyright 2026 The hevsize Authors.
//
// The one text schema of hevsize: the proto3 JSON form of the hevsize.v1
// messages (protobuf's JsonStringToMessage / MessageToJsonString). It is the
// study-spec file format of `hevsize submit` and `hevsize-engine study
// --spec`, and the form of every `--json` output of the client and of
// `hevsize-engine study --json`, so a spec printed by one command is accepted
// by the other, and grpcurl speaks it too.
//
// Parsing accepts both the lowerCamelCase JSON names ("doeSize") and the
// proto field names ("doe_size"), enums by name or number; an unknown field is
// INVALID_ARGUMENT naming it and the source ("spec.json: unknown field
// 'doe' ..."), never ignored. Printing uses the lowerCamelCase names, two-space
// indentation, and leaves fields at their defaults out.
//
// Pure functions; thread-safe.
#ifndef HEVSIZE_API_PROTO_JSON_H_
#define HEVSIZE_API_PROTO_JSON_H_

#include <string>
#include <string_view>

#include <google/protobuf/message.h>

#include "engine/common/status.h"
#include "hevsize/v1/sizing_service.pb.h"

namespace hevsize::api {

// Parses `text` (from `source`, a file name or "stdin", used in messages) into
// `out` (cleared first). INVALID_ARGUMENT on malformed JSON, an unknown field,
// a wrong type or an unknown enum name.
Status MessageFromJsonText(std::string_view text, std::string_view source, google::protobuf::Message* out);

// The proto3 JSON of `m`, indented, ending in a newline.
std::string MessageToJsonText(const google::protobuf::Message& m);

// A StudySpec in proto3 JSON. Only the syntax is checked here; the values are
// checked by StudySpecFromProto (api/convert.h).
StatusOr<hevsize::v1::StudySpec> StudySpecFromJsonText(std::string_view text, std::string_view source);

}  // namespace hevsize::api

#endif  // HEVSIZE_API_PROTO_JSON_H_
