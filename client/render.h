// Copyright 2026 The hevsize Authors.
//
// The client's renderings of service replies: text tables and lines for
// people and CSV for spreadsheets (JSON: api::MessageToJsonText). Pure functions of
// the messages (no I/O); reentrant.
#ifndef HEVSIZE_CLIENT_RENDER_H_
#define HEVSIZE_CLIENT_RENDER_H_

#include <google/protobuf/repeated_ptr_field.h>

#include <string>
#include <vector>

#include "hevsize/v1/sizing_service.pb.h"

namespace hevsize::client {

// Text helpers shared with the commands: `s` left- / right-aligned in `width`
// columns (never cut); `s` with every line break replaced by a space and
// then escaped and cut to kMaxShownBytes (api::DisplayString: a control
// byte or an ESC sequence from a server never reaches the terminal).
std::string PadRight(std::string s, size_t width);
std::string PadLeft(std::string s, size_t width);
inline constexpr size_t kMaxShownBytes = 4096;
std::string OneLine(std::string s);
// An untrusted id or name from a reply (study id, study name, cycle name,
// constraint name): escaped and cut to kMaxShownNameBytes.
inline constexpr size_t kMaxShownNameBytes = 200;
std::string Untrusted(const std::string& s);

// SUCCEEDED, FAILED or CANCELLED.
bool IsFinished(hevsize::v1::StudyState s);


// A Unix time [s] as UTC to the minute, "2026-12-22 02:54Z"; "-" for 0, a
// negative or a non-finite value.
std::string FormatUnixTime(double unix_s);

// "42s", "3m12s", "1h05m"; "--" for a negative or non-finite value.
std::string FormatDuration(double seconds);

// "STUDY_STATE_RUNNING" -> "RUNNING", "EVALUATION_STATUS_OPTIMAL" -> "OPTIMAL",
// "STUDY_PHASE_FINAL_CHECK" -> "FINAL_CHECK".
std::string StateName(hevsize::v1::StudyState s);
std::string PhaseName(hevsize::v1::StudyPhase p);
std::string EvaluationStatusName(hevsize::v1::EvaluationStatus s);

// The one-line progress of a study, at most 80 columns, e.g.
//   "DOE         [########--------]  20/40  best 31.520 L/100 km  ETA 3m12s"
//   "optimizer 3 [############----] 130/600  best TCO 86 780 $  ETA 12m05s"
// A queued study shows "queued"; a finished one its state and elapsed time.
std::string FormatProgressLine(const hevsize::v1::StudyProgress& p, hevsize::v1::StudyState state);

// "mot_tor=1.63,mot_spd=1,..." with 4 significant digits (for reading, not
// for parsing back: FormatDesign in the engine is exact).
std::string CompactDesign(const hevsize::v1::DesignVariables& d);

// Multi-line text of `status` (and the end of `watch`): id, name, state,
// phase, iteration, done/planned, cache hits, best, elapsed, ETA,
// termination and message; when the study has both a baseline and an
// optimum, the Table 3 comparison (ComparisonTable). Ends with '\n'.
std::string StudyStatusText(const hevsize::v1::Study& study);

// The Table 3 comparison: its title naming the objective and unit, the fuel
// and TCO changes, and the rows of study.result().table3 in physical units
// (report::Table3Text; none in a summary view), then why the baseline or
// optimum is infeasible. Ends with '\n'.
std::string ComparisonTable(const hevsize::v1::Study& study);
// A Pareto study's front: one line per point by increasing retail cost (the
// TCO optimum marked), then the counts. Ends with '\n'.
std::string ParetoFrontText(const hevsize::v1::ParetoFront& front);

// Multi-line text of one evaluation (evaluate, lookup): status, L/100 km and
// fuel g (when OPTIMAL), message, constraints (value / bound, ok), cache hit,
// compute time, key. Ends with '\n'.
std::string EvaluationText(const hevsize::v1::DesignEvaluation& e);

// The battery wear of an OPTIMAL evaluation with wear (model spec section
// 13; hevsize-2027), one line without '\n': "pack life 414117 km (9.62
// years), damage 0.02415 %/100 km, peak 3.12 C, RMS 0.95 C, 1234 full
// cycles per pack"; "" when it has none.
std::string WearText(const hevsize::v1::DesignEvaluation& e);
// Its pack replacements (model spec section 13.2), one line without '\n':
// "1 replacement (at 9.62 years): 9900 $, credit 9514 $, net 386 $";
// "" when the evaluation has none (no wear or no TCO).
std::string ReplacementText(const hevsize::v1::DesignEvaluation& e);

// The table of `cycles`: name, source, samples, duration, distance,
// max/mean speed.
std::string CyclesTable(const hevsize::v1::ListCyclesResponse& r);
// GetServerInfo as "label  value" lines (`hevsize info`).
std::string ServerInfoText(const hevsize::v1::ServerInfo& info);

// The table of `list`: id, state, phase, done/planned, best, created, name.
std::string StudiesTable(const std::vector<hevsize::v1::Study>& studies);

// The lines of `lookup`: one per design ("   1  mot_tor=...  found  OPTIMAL
// 28.930 L/100 km  2000.0 g  key K" or "... not found"), then
// "found F of N". `designs` are the designs asked for, in order.
std::string LookupText(const std::vector<hevsize::v1::DesignVariables>& designs,
                       const hevsize::v1::LookupDesignsResponse& r);

}  // namespace hevsize::client

#endif  // HEVSIZE_CLIENT_RENDER_H_
