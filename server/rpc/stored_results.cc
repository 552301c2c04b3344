// Copyright 2026 The hevsize Authors.
#include "server/rpc/stored_results.h"

#include <google/protobuf/io/coded_stream.h>

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>

namespace hevsize::server {
namespace {

using google::protobuf::io::CodedInputStream;

// The wire format (protobuf's encoding documentation): a tag is the field
// number << 3 | the wire type. Only CodedInputStream, the public reader, is
// used: protobuf's own tag helpers (WireFormatLite) are internal API.
enum WireType : std::uint32_t {
  kVarint = 0,
  kFixed64 = 1,
  kLengthDelimited = 2,
  kStartGroup = 3,
  kEndGroup = 4,
  kFixed32 = 5,
};
int FieldOf(std::uint32_t tag) { return static_cast<int>(tag >> 3); }
std::uint32_t WireTypeOf(std::uint32_t tag) { return tag & 7; }

// A reader over `bytes` that may read all of them (the default total limit
// is 64 MiB; a result is not bounded by it).
void Limit(const std::string& bytes, CodedInputStream* in) {
  in->SetTotalBytesLimit(static_cast<int>(std::min<std::size_t>(bytes.size() + 1, INT32_MAX)));
}

bool SkipField(CodedInputStream* in, std::uint32_t tag);

// The fields of a group after its start tag, up to its end tag or the end of
// the input (in->LastTagWas tells which).
bool SkipGroupFields(CodedInputStream* in) {
  while (true) {
    const std::uint32_t tag = in->ReadTag();
    if (tag == 0 || WireTypeOf(tag) == kEndGroup) return true;
    if (!SkipField(in, tag)) return false;
  }
}

// Skips the value of the field whose tag `tag` was just read, as the parser
// skips an unknown field; false when it is malformed (field number 0, wire
// type 6 or 7, an end group without its start, a group whose end tag is
// missing or another field's, a value past the end).
bool SkipField(CodedInputStream* in, std::uint32_t tag) {
  if (FieldOf(tag) == 0) return false;
  switch (WireTypeOf(tag)) {
    case kVarint: {
      std::uint64_t value = 0;
      return in->ReadVarint64(&value);
    }
    case kFixed64: {
      std::uint64_t value = 0;
      return in->ReadLittleEndian64(&value);
    }
    case kLengthDelimited: {
      std::uint32_t length = 0;
      return in->ReadVarint32(&length) && in->Skip(static_cast<int>(length));
    }
    case kStartGroup: {
      if (!in->IncrementRecursionDepth() || !SkipGroupFields(in)) return false;
      in->DecrementRecursionDepth();
      return in->LastTagWas((tag & ~7u) | kEndGroup);
    }
    case kFixed32: {
      std::uint32_t value = 0;
      return in->ReadLittleEndian32(&value);
    }
    default: return false;
  }
}

}  // namespace

bool ParseResultSummary(const std::string& bytes, hevsize::v1::Study* p) {
  CodedInputStream in(reinterpret_cast<const std::uint8_t*>(bytes.data()), static_cast<int>(bytes.size()));
  Limit(bytes, &in);
  while (true) {
    const std::uint32_t tag = in.ReadTag();
    if (tag == 0) return in.ExpectAtEnd();  // the end, or a malformed tag
    const int field = FieldOf(tag);
    const std::uint32_t wire = WireTypeOf(tag);
    if ((field == hevsize::v1::StudyResult::kBaselineFieldNumber ||
         field == hevsize::v1::StudyResult::kOptimumFieldNumber) &&
        wire == kLengthDelimited) {
      std::uint32_t length = 0;
      std::string sub;
      if (!in.ReadVarint32(&length) || !in.ReadString(&sub, static_cast<int>(length))) return false;
      hevsize::v1::DesignEvaluation* e =
          field == hevsize::v1::StudyResult::kBaselineFieldNumber ? p->mutable_baseline() : p->mutable_optimum();
      if (!e->MergeFromString(sub)) return false;  // a repeated singular field merges, as ParseFromString does
    } else if (field == hevsize::v1::StudyResult::kImprovementPercentFieldNumber && wire == kFixed64) {
      std::uint64_t bits = 0;
      if (!in.ReadLittleEndian64(&bits)) return false;
      p->set_improvement_percent(std::bit_cast<double>(bits));
    } else if (!SkipField(&in, tag)) {
      return false;
    }
  }
}

bool ParseResultWithoutLists(const std::string& bytes, hevsize::v1::StudyResult* out) {
  CodedInputStream in(reinterpret_cast<const std::uint8_t*>(bytes.data()), static_cast<int>(bytes.size()));
  Limit(bytes, &in);
  std::string kept;
  while (true) {
    const int start = in.CurrentPosition();
    const std::uint32_t tag = in.ReadTag();
    if (tag == 0) {
      if (!in.ExpectAtEnd()) return false;
      break;
    }
    if (!SkipField(&in, tag)) return false;
    const int field = FieldOf(tag);
    if (field == hevsize::v1::StudyResult::kEvaluationsFieldNumber ||
        field == hevsize::v1::StudyResult::kIterationsFieldNumber) {
      continue;
    }
    kept.append(bytes, static_cast<std::size_t>(start), static_cast<std::size_t>(in.CurrentPosition() - start));
  }
  return out->ParseFromString(kept);
}

}  // namespace hevsize::server
