// Copyright 2026 The hevsize Authors.
//
// The evaluation commands of `hevsize` (evaluate, lookup, export, report;
// Session, client/session.h) and their local inputs (client/commands.h).
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "api/convert.h"
#include "api/evaluation_table.h"
#include "api/proto_json.h"
#include "client/commands.h"
#include "client/render.h"
#include "client/report.h"
#include "client/session.h"
#include "engine/common/json.h"
#include "engine/powertrain/design_variables.h"

namespace hevsize::client {

namespace v1 = hevsize::v1;

namespace {

constexpr int kLookupBatch = 1000;   // LookupDesignsRequest allows 10000
constexpr int kListPageSize = 1000;  // ListEvaluationsRequest maximum

std::string Trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

}  // namespace

// ---------------------------------------------------------------------------
// Inputs

StatusOr<v1::DesignVariables> ParseDesign(std::string_view text) {
  HEVSIZE_ASSIGN_OR_RETURN(const engine::DesignVariables d, engine::ParseDesignArgument(text));
  return api::DesignToProto(d);
}

StatusOr<std::vector<v1::DesignVariables>> ParseDesignList(const std::vector<std::string>& design_flags,
                                                           std::string_view file_text, std::string_view file_name) {
  std::vector<v1::DesignVariables> out;
  for (const std::string& t : design_flags) {
    auto d = ParseDesign(t);
    if (!d.ok()) return InvalidArgumentError("--design '" + t + "': " + d.status().message());
    out.push_back(*d);
  }
  size_t line_no = 0;
  size_t pos = 0;
  while (pos < file_text.size()) {
    size_t end = file_text.find('\n', pos);
    if (end == std::string_view::npos) end = file_text.size();
    ++line_no;
    const std::string line = Trim(file_text.substr(pos, end - pos));
    pos = end + 1;
    if (line.empty() || line[0] == '#') continue;
    auto d = ParseDesign(line);
    if (!d.ok()) {
      return InvalidArgumentError(std::string(file_name) + ":" + std::to_string(line_no) + ": " + d.status().message());
    }
    out.push_back(*d);
  }
  if (out.empty()) return InvalidArgumentError("no design given (--design SPEC or --designs-file FILE)");
  return out;
}

StatusOr<std::vector<v1::CycleRef>> ParseCycleFlags(const std::vector<std::string>& values) {
  std::vector<v1::CycleRef> out;
  for (const std::string& v : values) {
    std::string name = v;
    double weight = 1;
    if (const size_t colon = v.rfind(':'); colon != std::string::npos) {
      name = v.substr(0, colon);
      const std::string w = v.substr(colon + 1);
      const auto r = std::from_chars(w.data(), w.data() + w.size(), weight);
      if (w.empty() || r.ec != std::errc() || r.ptr != w.data() + w.size() || !std::isfinite(weight) ||
          !(weight > 0)) {
        return InvalidArgumentError("--cycle '" + v + "': the weight '" + w + "' is not a positive number");
      }
    }
    const Status s = api::ValidateCycleName(name, "--cycle");
    if (!s.ok()) return s;
    v1::CycleRef ref;
    ref.set_name(name);
    ref.set_weight(weight);
    out.push_back(ref);
  }
  return out;
}

// ---------------------------------------------------------------------------
// Running

v1::ModelSelection Session::ModelFlags() const {
  v1::ModelSelection m;
  m.set_profile(inv_.profile);
  m.set_payload_kg(inv_.payload_kg);
  return m;
}

v1::DpSettings Session::DpFlags() const {
  v1::DpSettings dp;
  dp.set_soc_step(inv_.soc_step.value_or(0));
  dp.set_torque_controls(inv_.controls.value_or(0));
  if (inv_.beta) dp.set_shift_penalty_g(*inv_.beta);
  if (inv_.min_span_cells) dp.set_min_span_cells(*inv_.min_span_cells);
  if (inv_.pack_wear_g_per_kwh) dp.set_pack_wear_g_per_kwh(*inv_.pack_wear_g_per_kwh);
  return dp;
}

int Session::Evaluate() {
  v1::EvaluateDesignRequest request;
  auto design = ParseDesign(inv_.design);
  if (!design.ok()) return BadInput(design.status());  // "design: bat_ah = 9 is outside ..."
  *request.mutable_design() = *design;
  auto cycles = ParseCycleFlags(inv_.cycles);
  if (!cycles.ok()) return BadInput(cycles.status());
  for (const v1::CycleRef& c : *cycles) *request.add_cycles() = c;
  *request.mutable_dp() = DpFlags();
  *request.mutable_model() = ModelFlags();
  const bool trajectory = inv_.trajectory.has_value();
  const std::string trajectory_path = inv_.trajectory.value_or("");
  request.set_include_trajectory(trajectory);
  // Open the output before the (possibly long) DP run, so that a bad path fails first.
  std::ofstream trajectory_out;
  if (trajectory) {
    trajectory_out.open(trajectory_path, std::ios::binary | std::ios::trunc);
    if (!trajectory_out) {
      return BadInput(InvalidArgumentError("--trajectory: cannot write '" + trajectory_path +
                                           "': " + std::strerror(errno)));
    }
  }
  v1::DesignEvaluation e;
  if (grpc::Status s = Call(&v1::SizingService::StubInterface::EvaluateDesign, request, &e); !s.ok()) {
    return Fail(s);
  }
  const int points = e.trajectory_size();
  if (trajectory) {
    trajectory_out << api::TrajectoryTableCsv(e.trajectory());
    trajectory_out.close();
    if (!trajectory_out) return BadInput(InvalidArgumentError("--trajectory: write to '" + trajectory_path + "' failed"));
    e.clear_trajectory();  // in the file, not in the printed result
  }
  if (inv_.json) {
    PrintJson(e);
  } else {
    out_ << EvaluationText(e);
    if (trajectory) out_ << PadRight("trajectory", 13) << points << " points -> " << trajectory_path << "\n";
  }
  if (trajectory && points == 0) {
    err_ << "hevsize: warning: no trajectory (status " << EvaluationStatusName(e.status()) << "); "
         << trajectory_path << " holds only the header\n";
  }
  return kExitOk;
}

int Session::Lookup() {
  std::string file_text;
  const std::string file_name = inv_.designs_file.value_or("");
  if (inv_.designs_file) {
    auto text = ReadFile(file_name, kMaxDesignsFileBytes, "--designs-file");
    if (!text.ok()) return BadInput(text.status());
    file_text = std::move(*text);
  }
  auto designs = ParseDesignList(inv_.designs, file_text, file_name);
  if (!designs.ok()) return BadInput(designs.status());
  auto cycles = ParseCycleFlags(inv_.cycles);
  if (!cycles.ok()) return BadInput(cycles.status());
  const v1::DpSettings dp = DpFlags();

  v1::LookupDesignsResponse combined;
  for (size_t begin = 0; begin < designs->size(); begin += kLookupBatch) {
    const size_t end = std::min(designs->size(), begin + kLookupBatch);
    v1::LookupDesignsRequest request;
    for (size_t i = begin; i < end; ++i) *request.add_designs() = (*designs)[i];
    for (const v1::CycleRef& c : *cycles) *request.add_cycles() = c;
    *request.mutable_dp() = dp;
    *request.mutable_model() = ModelFlags();
    v1::LookupDesignsResponse page;
    if (grpc::Status s = Call(&v1::SizingService::StubInterface::LookupDesigns, request, &page); !s.ok()) {
      return Fail(s);
    }
    const int n = static_cast<int>(end - begin);
    if (page.evaluations_size() != n || page.found_size() != n) {
      return Fail(grpc::Status(grpc::StatusCode::INTERNAL,
                               "LookupDesigns answered " + std::to_string(page.evaluations_size()) +
                                   " evaluations and " + std::to_string(page.found_size()) + " flags for " +
                                   std::to_string(n) + " designs"));
    }
    for (v1::DesignEvaluation& e : *page.mutable_evaluations()) *combined.add_evaluations() = std::move(e);
    for (bool f : page.found()) combined.add_found(f);
  }
  if (inv_.json) {
    PrintJson(combined);
    return kExitOk;
  }
  out_ << LookupText(*designs, combined);
  return kExitOk;
}

grpc::Status Session::ListAllEvaluations(const std::string& study_id,
                                         google::protobuf::RepeatedPtrField<v1::DesignEvaluation>* all) {
  v1::ListEvaluationsRequest request;
  request.set_study_id(study_id);
  request.set_page_size(kListPageSize);
  while (true) {
    v1::ListEvaluationsResponse page;
    if (grpc::Status s = Call(&v1::SizingService::StubInterface::ListEvaluations, request, &page); !s.ok()) {
      return s;
    }
    for (v1::DesignEvaluation& e : *page.mutable_evaluations()) *all->Add() = std::move(e);
    if (page.next_page_token().empty()) return grpc::Status::OK;
    if (page.next_page_token() == request.page_token()) {
      return grpc::Status(grpc::StatusCode::INTERNAL, "the server returned the same page token twice");
    }
    request.set_page_token(page.next_page_token());
  }
}

// `hevsize report ID --out DIR` (report.h): the directory is checked first,
// then GetStudy, the stored rows when the result holds no evaluations, the
// baseline's and the optimum's trajectories, and the files are written.
int Session::Report() {
  const std::string& id = Arg(0);
  const std::string& dir = inv_.report_dir;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return BadInput(InvalidArgumentError("--out: cannot create directory '" + dir + "': " + ec.message()));
  const std::string probe = dir + "/.hevsize-report-probe";
  {
    std::ofstream f(probe, std::ios::binary | std::ios::trunc);
    if (!f) {
      return BadInput(InvalidArgumentError("--out: cannot write in '" + dir + "': " + std::strerror(errno)));
    }
  }
  std::filesystem::remove(probe, ec);

  v1::GetStudyRequest get;
  get.set_id(id);
  v1::Study study;
  if (grpc::Status s = Call(&v1::SizingService::StubInterface::GetStudy, get, &study); !s.ok()) return Fail(s);
  if (Status s = CheckReportable(study); !s.ok()) {
    return Fail(grpc::Status(grpc::StatusCode::FAILED_PRECONDITION, s.message()));
  }
  std::vector<v1::DesignEvaluation> rows;
  if (study.result().evaluations_size() == 0) {
    google::protobuf::RepeatedPtrField<v1::DesignEvaluation> all;
    if (grpc::Status s = ListAllEvaluations(id, &all); !s.ok()) return Fail(s);
    rows.assign(all.begin(), all.end());
  }
  std::vector<ReportDesign> designs;
  if (!inv_.no_trajectories) {
    const v1::StudyResult& r = study.result();
    std::vector<std::pair<std::string, v1::DesignVariables>> wanted;
    if (r.has_baseline()) wanted.push_back({"baseline", r.baseline().design()});
    if (r.has_optimum()) wanted.push_back({"optimum", r.optimum().design()});
    for (const auto& [name, design] : wanted) {
      v1::EvaluateDesignRequest request;
      *request.mutable_design() = design;
      if (study.spec().cycles_size() > 0) *request.add_cycles() = study.spec().cycles(0);
      *request.mutable_dp() = study.spec().dp();
      *request.mutable_model() = study.spec().model();
      *request.mutable_cost() = study.spec().cost();
      request.set_include_trajectory(true);
      ReportDesign d;
      d.name = name;
      if (grpc::Status s = Call(&v1::SizingService::StubInterface::EvaluateDesign, request, &d.evaluation); !s.ok()) {
        const int code = Fail(s);
        err_ << "hevsize: report: the " << name << "'s trajectory needs EvaluateDesign (a submitter token); "
             << "--no-trajectories leaves the design figures out\n";
        return code;
      }
      designs.push_back(std::move(d));
    }
  }
  std::vector<std::string> notes;
  auto files = BuildReport(study, rows, designs, inv_.report, &notes);
  if (!files.ok()) return BadInput(files.status());
  for (const ReportFile& f : *files) {
    const std::string path = dir + "/" + f.name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) return BadInput(InvalidArgumentError("--out: cannot write '" + path + "': " + std::strerror(errno)));
    out << f.content;
    out.close();
    if (!out) return BadInput(InvalidArgumentError("--out: write to '" + path + "' failed"));
  }
  for (const std::string& n : notes) err_ << "hevsize: report: not drawn: " << n << "\n";
  if (inv_.json) {
    Json j = Json::Object();
    j["study"] = id;
    j["out"] = dir;
    Json names = Json::Array();
    for (const ReportFile& f : *files) names.push_back(f.name);
    j["files"] = names;
    Json skipped = Json::Array();
    for (const std::string& n : notes) skipped.push_back(n);
    j["notDrawn"] = skipped;
    out_ << j.Dump() << "\n";
  } else {
    for (const ReportFile& f : *files) out_ << dir << "/" << f.name << "\n";
  }
  err_ << "hevsize: wrote " << files->size() << " files to " << dir << "\n";
  return kExitOk;
}

int Session::Export() {
  const bool csv = inv_.csv;
  if (csv == inv_.json) return BadInput(InvalidArgumentError("export: give exactly one of --csv and --json"));
  v1::ListEvaluationsResponse combined;  // every page; no next_page_token
  google::protobuf::RepeatedPtrField<v1::DesignEvaluation>& all = *combined.mutable_evaluations();
  if (grpc::Status s = ListAllEvaluations(Arg(0), &all); !s.ok()) return Fail(s);
  std::string text;
  if (csv) {
    // The study gives the objective and each row's point (phase, iteration,
    // scaled constraints): the one evaluations table (docs/reference/tables.md).
    v1::GetStudyRequest get;
    get.set_id(Arg(0));
    v1::Study study;
    if (grpc::Status s = Call(&v1::SizingService::StubInterface::GetStudy, get, &study); !s.ok()) return Fail(s);
    text = api::EvaluationTableCsv(all, &study);
  } else {
    text = api::MessageToJsonText(combined);
  }
  const std::string& path = inv_.out;
  if (path == "-") {
    out_ << text;
    return kExitOk;
  }
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return BadInput(InvalidArgumentError("--out: cannot write '" + path + "': " + std::strerror(errno)));
  f << text;
  f.close();
  if (!f) return BadInput(InvalidArgumentError("--out: write to '" + path + "' failed"));
  err_ << "hevsize: wrote " << all.size() << " evaluations to " << path << "\n";
  return kExitOk;
}

}  // namespace hevsize::client
