// Copyright 2026 The hevsize Authors.
#include "api/proto_json.h"

#include "engine/common/check.h"

#include <google/protobuf/util/json_util.h>

namespace hevsize::api {

Status MessageFromJsonText(std::string_view text, std::string_view source, google::protobuf::Message* out) {
  out->Clear();
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;  // an unknown field is a named error
  options.case_insensitive_enum_parsing = false;
  const auto status =
      google::protobuf::util::JsonStringToMessage(google::protobuf::StringPiece(text.data(), text.size()), out, options);
  if (!status.ok()) {
    out->Clear();
    return InvalidArgumentError(std::string(source) + ": not a valid " + out->GetDescriptor()->full_name() +
                                " in proto3 JSON: " + std::string(status.message()));
  }
  return OkStatus();
}

std::string MessageToJsonText(const google::protobuf::Message& m) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.preserve_proto_field_names = false;
  options.always_print_primitive_fields = false;
  std::string out;
  const auto status = google::protobuf::util::MessageToJsonString(m, &out, options);
  // Printing fails only on a message with an invalid Any or a non-UTF-8
  // string; the server and tools never build one.
  HEVSIZE_CHECK(status.ok()) << "proto3 JSON printing failed: " << status.message();
  if (out.empty() || out.back() != '\n') out += '\n';
  return out;
}

StatusOr<hevsize::v1::StudySpec> StudySpecFromJsonText(std::string_view text, std::string_view source) {
  hevsize::v1::StudySpec spec;
  HEVSIZE_RETURN_IF_ERROR(MessageFromJsonText(text, source, &spec));
  return spec;
}

}  // namespace hevsize::api
