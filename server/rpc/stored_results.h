// Copyright 2026 The hevsize Authors.
//
// A study's stored result (StoredStudy::result: a serialized
// hevsize.v1.StudyResult) read for the views of the Study message without
// parsing what a view leaves out: the per-evaluation lists grow with the
// study (100 000 points: 15 MB), and ListStudies reads a page of studies.
// The service's StudyToProto (sizing_service.cc) uses them; the full view is
// StudyResult::ParseFromString.
//
// The fields they read get the values StudyResult::ParseFromString gives
// them (a message field that occurs twice is merged, a scalar's last
// occurrence wins); the fields they skip are checked for their framing only
// (tags, lengths, groups), not parsed.
//
// Thread-safe (pure functions).
#ifndef HEVSIZE_SERVER_RPC_STORED_RESULTS_H_
#define HEVSIZE_SERVER_RPC_STORED_RESULTS_H_

#include <string>

#include "hevsize/v1/sizing_service.pb.h"

namespace hevsize::server {

// Study.baseline, optimum and improvement_percent from a serialized
// StudyResult, reading only its fields 4, 6 and 7 (the others are skipped
// unparsed) into `p`, whose other fields are left as they are. False when
// the bytes are not a valid message.
bool ParseResultSummary(const std::string& bytes, hevsize::v1::Study* p);

// A serialized StudyResult without its fields evaluations (9) and
// iterations (10): the other fields' bytes are kept as they are and parsed
// into `out`, the two lists are skipped unparsed. False when the bytes are
// not a valid message.
bool ParseResultWithoutLists(const std::string& bytes, hevsize::v1::StudyResult* out);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_RPC_STORED_RESULTS_H_
