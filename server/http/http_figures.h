// Copyright 2026 The hevsize Authors.
//
// The dashboard's figures: SVG drawn by hevsize_figures (figures/figures.h)
// from a study's StudyView, served by the JSON API (server/http/http_api.h) at
//
//   GET /api/v1/studies/{id}/figures/NAME.svg      image/svg+xml
//       history | iterations | parallel | effects | contour-doh | pareto-front
//       scatter?x=VAR&y=VAR (default motorp, vdscale) | contour?x=VAR&y=VAR
//       slice?var=VAR (default i0);  every one also ?width=PX&height=PX
//       (FigureOptions: [160, 4000] x [120, 4000], default 640 x 400) and
//       ?max_points=N (data elements drawn at most, [10, 10^6], default 2000;
//       beyond it the figure is downsampled and says "N of M shown")
//   GET /api/v1/studies/{id}/figures/table3.html    text/html (a <table> fragment)
//   GET /api/v1/studies/{id}/figures/robustness.html  text/html: the near-optimal set,
//                                                   the multi-start and the warnings
//   GET /api/v1/studies/{id}/designs/{which}/figures/NAME.svg
//       design | engine-map | cycle  (the design's DP trajectory)
//
// Views are cached per study (at most `max_cached_studies`, least recently
// used dropped) and brought up to date on each request: a finished study's
// view is built once from GetStudy's result (StudyViewFromStudy) and then
// served without any store read (a finished study never changes); a running
// study's is built from its stored events, read incrementally after the
// view's last_sequence (AppendEvent on a copy, so a live refresh reads only
// the new events). A view is immutable once built: one study's update runs
// under its own lock (the requests of one page share one build), and the
// figures are drawn from the shared view outside it, in parallel.
//
// Thread-safe.
#ifndef HEVSIZE_SERVER_HTTP_HTTP_FIGURES_H_
#define HEVSIZE_SERVER_HTTP_HTTP_FIGURES_H_

#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include <grpcpp/grpcpp.h>

#include "absl/base/thread_annotations.h"
#include "hevsize/v1/sizing_service.pb.h"
#include "server/http/http_api.h"
#include "server/common/mutex.h"
#include "server/rpc/sizing_service.h"
#include "server/store/store.h"

namespace hevsize::figures {
struct StudyView;
}

namespace hevsize::server {

struct DashboardFiguresOptions {
  int max_cached_studies = 8;  // [1, 1000]
};

class DashboardFigures {
 public:
  // `service` and `store` as DashboardApi's; both outlive this.
  DashboardFigures(SizingServiceImpl* service, Store* store, DashboardFiguresOptions options = {});
  ~DashboardFigures();

  // Draws study `id`'s figure `file` ("history.svg", "table3.html", ...).
  // NOT_FOUND for an unknown study or figure name, INVALID_ARGUMENT for a
  // bad parameter (naming it).
  grpc::Status StudyFigure(const std::string& id, const std::string& file, const QueryParams& params, HttpReply* out);

  // Study `id`'s current view (shared, immutable): what the design
  // endpoints resolve baseline, optimum and point-K with.
  grpc::Status View(const std::string& id, std::shared_ptr<const figures::StudyView>* out);

  // Draws figure `file` ("design.svg", "engine-map.svg", "cycle.svg") of one
  // evaluated design with its trajectory `e` (titled `label`), the model of
  // `spec`.
  static grpc::Status DesignFigure(const hevsize::v1::StudySpec& spec, const std::string& label,
                                   const hevsize::v1::DesignEvaluation& e, const std::string& file,
                                   const QueryParams& params, HttpReply* out);

 private:
  struct Entry;
  // Brings the entry's view up to date (under its lock).
  grpc::Status Update(const std::string& id, Entry* entry);

  SizingServiceImpl* const service_;
  Store* const store_;
  const DashboardFiguresOptions options_;

  Mutex mu_;
  std::map<std::string, std::shared_ptr<Entry>> entries_ ABSL_GUARDED_BY(mu_);
  std::list<std::string> lru_ ABSL_GUARDED_BY(mu_);  // most recent first
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_HTTP_HTTP_FIGURES_H_
