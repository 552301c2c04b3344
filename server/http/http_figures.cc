// Copyright 2026 The hevsize Authors.
#include "server/http/http_figures.h"

#include <algorithm>
#include <optional>
#include <utility>
#include <vector>

#include "api/display.h"
#include "figures/figures.h"
#include "server/study/study_record.h"

namespace hevsize::server {

namespace {

constexpr int kEventsPerRead = 10000;

grpc::Status Invalid(const std::string& m) { return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, m); }

grpc::Status FromStatus(const Status& s) {
  return grpc::Status(static_cast<grpc::StatusCode>(static_cast<int>(s.code())), s.message());
}

grpc::Status FigureOptionsFrom(const QueryParams& params, figures::FigureOptions* o) {
  long long w = 0, h = 0;
  if (grpc::Status s = IntParam(params, "width", 160, 4000, static_cast<long long>(o->width_px), &w); !s.ok()) return s;
  if (grpc::Status s = IntParam(params, "height", 120, 4000, static_cast<long long>(o->height_px), &h); !s.ok()) {
    return s;
  }
  long long max_points = 0;
  if (grpc::Status s = IntParam(params, "max_points", 10, 1000000, o->max_points, &max_points); !s.ok()) return s;
  o->width_px = static_cast<double>(w);
  o->height_px = static_cast<double>(h);
  o->max_points = static_cast<int>(max_points);
  if (Status s = figures::ValidateFigureOptions(*o); !s.ok()) return FromStatus(s);
  return grpc::Status::OK;
}

std::string Param(const QueryParams& params, const std::string& name, const std::string& fallback) {
  auto it = params.find(name);
  return it == params.end() ? fallback : it->second;
}

void Svg(std::string svg, HttpReply* out) {
  out->status = 200;
  out->content_type = "image/svg+xml";
  out->body = std::move(svg);
}

}  // namespace

struct DashboardFigures::Entry {
  Mutex mu;  // held while the view is brought up to date (Update); guards the fields below
  std::shared_ptr<const figures::StudyView> view;  // immutable once published
  bool from_result = false;        // built from a finished study's result: never changes
  std::int64_t row_sequence = -1;  // studies.last_sequence when built
  std::optional<StoredStudyState> row_state;  // studies.state when built
};

DashboardFigures::DashboardFigures(SizingServiceImpl* service, Store* store, DashboardFiguresOptions options)
    : service_(service), store_(store), options_(options) {}

DashboardFigures::~DashboardFigures() = default;

grpc::Status DashboardFigures::View(const std::string& id, std::shared_ptr<const figures::StudyView>* out) {
  if (id.empty() || id.size() > kMaxIdBytes) return Invalid("study id is empty or longer than 128 bytes");
  std::shared_ptr<Entry> entry;
  {
    MutexLock l(&mu_);
    auto it = entries_.find(id);
    if (it == entries_.end()) {
      it = entries_.emplace(id, std::make_shared<Entry>()).first;
      lru_.push_front(id);
      while (static_cast<int>(lru_.size()) > options_.max_cached_studies) {
        entries_.erase(lru_.back());  // a request still drawing keeps its shared_ptr
        lru_.pop_back();
      }
    } else {
      lru_.remove(id);
      lru_.push_front(id);
    }
    entry = it->second;
  }
  MutexLock lock(&entry->mu);
  if (!entry->from_result) {
    if (grpc::Status s = Update(id, entry.get()); !s.ok()) return s;
  }
  *out = entry->view;
  return grpc::Status::OK;
}

grpc::Status DashboardFigures::Update(const std::string& id, Entry* e) {
  // The row first (one indexed read): unchanged sequence and state, the
  // cached view is current.
  auto row = store_->GetStudyState(id);  // not the spec and result bytes
  if (!row.ok()) return ClientMessage("DashboardFigures", ToGrpc(row.status()));
  if (!*row) return grpc::Status(grpc::StatusCode::NOT_FOUND, "study '" + api::DisplayString(id) + "' does not exist");
  const Store::StudyState r = **row;
  if (e->view && e->row_sequence == r.last_sequence && e->row_state == r.state) return grpc::Status::OK;

  const bool finished = IsFinished(r.state);
  std::shared_ptr<figures::StudyView> next;
  if (finished || !e->view) {
    grpc::ServerContext context;
    hevsize::v1::GetStudyRequest req;
    req.set_id(id);
    hevsize::v1::Study study;
    if (grpc::Status s = service_->GetStudy(&context, &req, &study); !s.ok()) return s;
    if (finished && study.has_result()) {
      e->view = std::make_shared<const figures::StudyView>(figures::StudyViewFromStudy(study));
      e->from_result = true;
      e->row_sequence = r.last_sequence;
      e->row_state = r.state;
      return grpc::Status::OK;
    }
    next = std::make_shared<figures::StudyView>(figures::StudyViewFromEvents(study, {}));
  } else {
    next = std::make_shared<figures::StudyView>(*e->view);  // requests drawing the old one keep it
  }
  // Running (or finished without a typed result): the events after the view's.
  hevsize::v1::StudyEvent event;
  while (true) {
    auto events = store_->ListEvents(id, next->last_sequence, kEventsPerRead);
    if (!events.ok()) return ClientMessage("DashboardFigures", ToGrpc(events.status()));
    for (const StoredEvent& stored : *events) {
      if (!event.ParseFromString(stored.payload)) {
        return grpc::Status(grpc::StatusCode::DATA_LOSS, "event " + std::to_string(stored.sequence) + " of study '" +
                                                             api::DisplayString(id) + "' is damaged");
      }
      figures::AppendEvent(event, next.get());
    }
    if (static_cast<int>(events->size()) < kEventsPerRead) break;
  }
  next->state = ToProto(r.state);
  e->view = std::move(next);
  e->row_sequence = r.last_sequence;
  e->row_state = r.state;
  return grpc::Status::OK;
}

grpc::Status DashboardFigures::StudyFigure(const std::string& id, const std::string& file, const QueryParams& params,
                                           HttpReply* out) {
  static const char* const kNames =
      "history.svg, iterations.svg, scatter.svg, parallel.svg, slice.svg, effects.svg, contour.svg, "
      "contour-doh.svg, pareto-front.svg, pareto-tco.svg, near-optimal.svg, table3.html, robustness.html";
  std::string known;
  if (file == "scatter.svg" || file == "contour.svg") {
    known = "x,y,width,height,max_points";
  } else if (file == "slice.svg") {
    known = "var,width,height,max_points";
  } else if (file == "effects.svg") {
    known = "max_terms,width,height,max_points";
  } else if (file == "table3.html" || file == "robustness.html") {
    known = "";
  } else if (file == "history.svg" || file == "iterations.svg" || file == "parallel.svg" ||
             file == "contour-doh.svg" || file == "pareto-front.svg" || file == "pareto-tco.svg" ||
             file == "near-optimal.svg") {
    known = "width,height,max_points";
  } else {
    return grpc::Status(grpc::StatusCode::NOT_FOUND,
                        "no figure '" + api::DisplayString(file, 64) + "' (figures: " + kNames + ")");
  }
  if (grpc::Status s = CheckKnownParams(params, known); !s.ok()) return s;
  figures::FigureOptions o;
  if (grpc::Status s = FigureOptionsFrom(params, &o); !s.ok()) return s;
  long long max_terms = 15;
  if (grpc::Status s = IntParam(params, "max_terms", 1, 45, 15, &max_terms); !s.ok()) return s;

  std::shared_ptr<const figures::StudyView> view;
  if (grpc::Status s = View(id, &view); !s.ok()) return s;
  if (file == "table3.html") {
    out->status = 200;
    out->content_type = "text/html; charset=utf-8";
    // The pack life and replacements beside the TCO (hevsize-2027), and a
    // Pareto study's front with them.
    out->body = figures::Table3Html(*view) + "<h4>Battery wear</h4>\n" + figures::WearTableHtml(*view);
    if (view->has_pareto) out->body += "<h4>The front</h4>\n" + figures::ParetoFrontTableHtml(*view);
    return grpc::Status::OK;
  }
  if (file == "robustness.html") {
    out->status = 200;
    out->content_type = "text/html; charset=utf-8";
    out->body = "<h4>The near-optimal set</h4>\n" + figures::NearOptimalTableHtml(*view) +
                "<h4>Multi-start</h4>\n" + figures::StartsTableHtml(*view) + "<h4>Warnings</h4>\n" +
                figures::WarningsHtml(*view);
    return grpc::Status::OK;
  }
  figures::StudyFigureArgs args;
  args.x = Param(params, file == "slice.svg" ? "var" : "x", file == "slice.svg" ? "i0" : args.x);
  args.y = Param(params, "y", args.y);
  args.max_terms = static_cast<int>(max_terms);
  auto svg = figures::StudyFigure(*view, file.substr(0, file.size() - 4), args, o);  // without ".svg"
  if (!svg.ok()) return FromStatus(svg.status());
  Svg(std::move(*svg), out);
  return grpc::Status::OK;
}

grpc::Status DashboardFigures::DesignFigure(const hevsize::v1::StudySpec& spec, const std::string& label,
                                            const hevsize::v1::DesignEvaluation& e, const std::string& file,
                                            const QueryParams& params, HttpReply* out) {
  if (file != "design.svg" && file != "engine-map.svg" && file != "cycle.svg") {
    return grpc::Status(grpc::StatusCode::NOT_FOUND, "no design figure '" + api::DisplayString(file, 64) +
                                                         "' (figures: design.svg, engine-map.svg, cycle.svg)");
  }
  if (grpc::Status s = CheckKnownParams(params, "width,height,max_points"); !s.ok()) return s;
  figures::FigureOptions o;
  if (grpc::Status s = FigureOptionsFrom(params, &o); !s.ok()) return s;
  if (file == "design.svg") {
    Svg(figures::DesignTimeSeriesFigure(label, e.trajectory(), o), out);
  } else if (file == "cycle.svg") {
    const std::string cycle = spec.cycles_size() > 0 ? spec.cycles(0).name() : "builtin";
    Svg(figures::DriveCycleFigure(figures::CycleTraceFromTrajectory(cycle, e.trajectory()), o), out);
  } else {
    auto svg = figures::EngineMapFigure(label, e.design(), spec.model(), e.trajectory(), o);
    if (!svg.ok()) return FromStatus(svg.status());
    Svg(std::move(*svg), out);
  }
  return grpc::Status::OK;
}

}  // namespace hevsize::server
