// Copyright 2026 The hevsize Authors.
#include "server/rpc/stored_results.h"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/wire_format_lite.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace hevsize::server {

bool ParseResultSummary(const std::string& bytes, hevsize::v1::Study* p) {
  using WireFormatLite = google::protobuf::internal::WireFormatLite;
  google::protobuf::io::CodedInputStream in(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                            static_cast<int>(bytes.size()));
  in.SetTotalBytesLimit(static_cast<int>(std::min<std::size_t>(bytes.size() + 1, INT32_MAX)));
  while (true) {
    const std::uint32_t tag = in.ReadTag();
    if (tag == 0) return in.ExpectAtEnd();  // the end, or a malformed tag
    const int field = static_cast<int>(WireFormatLite::GetTagFieldNumber(tag));
    const auto wire = WireFormatLite::GetTagWireType(tag);
    if ((field == hevsize::v1::StudyResult::kBaselineFieldNumber ||
         field == hevsize::v1::StudyResult::kOptimumFieldNumber) &&
        wire == WireFormatLite::WIRETYPE_LENGTH_DELIMITED) {
      std::uint32_t length = 0;
      std::string sub;
      if (!in.ReadVarint32(&length) || !in.ReadString(&sub, static_cast<int>(length))) return false;
      hevsize::v1::DesignEvaluation* e =
          field == hevsize::v1::StudyResult::kBaselineFieldNumber ? p->mutable_baseline() : p->mutable_optimum();
      if (!e->MergeFromString(sub)) return false;  // a repeated singular field merges, as ParseFromString does
    } else if (field == hevsize::v1::StudyResult::kImprovementPercentFieldNumber &&
               wire == WireFormatLite::WIRETYPE_FIXED64) {
      std::uint64_t bits = 0;
      if (!in.ReadLittleEndian64(&bits)) return false;
      p->set_improvement_percent(WireFormatLite::DecodeDouble(bits));
    } else if (!WireFormatLite::SkipField(&in, tag)) {
      return false;
    }
  }
}

bool ParseResultWithoutLists(const std::string& bytes, hevsize::v1::StudyResult* out) {
  using WireFormatLite = google::protobuf::internal::WireFormatLite;
  google::protobuf::io::CodedInputStream in(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                            static_cast<int>(bytes.size()));
  in.SetTotalBytesLimit(static_cast<int>(std::min<std::size_t>(bytes.size() + 1, INT32_MAX)));
  std::string kept;
  while (true) {
    const int start = in.CurrentPosition();
    const std::uint32_t tag = in.ReadTag();
    if (tag == 0) {
      if (!in.ExpectAtEnd()) return false;
      break;
    }
    if (!WireFormatLite::SkipField(&in, tag)) return false;
    const int field = static_cast<int>(WireFormatLite::GetTagFieldNumber(tag));
    if (field == hevsize::v1::StudyResult::kEvaluationsFieldNumber ||
        field == hevsize::v1::StudyResult::kIterationsFieldNumber) {
      continue;
    }
    kept.append(bytes, static_cast<std::size_t>(start), static_cast<std::size_t>(in.CurrentPosition() - start));
  }
  return out->ParseFromString(kept);
}

}  // namespace hevsize::server
