// Copyright 2026 The hevsize Authors.
//
// hevsize_figures: the paper's figures and optuna-dashboard-like study views
// as self-contained SVG, drawn by the server's dashboard and by
// `hevsize report`. Pure C++: inputs are hevsize.v1 proto messages (and the
// engine model where physics is needed: the fuel map of a design's scaled
// engine); no gRPC, SQLite or server code.
//
// Usage
//
//   hevsize::v1::Study study = ...;                          // GetStudy
//   figures::StudyView view = figures::StudyViewFromStudy(study);
//   std::string svg = figures::HistoryFigure(view);           // one <svg> element
//   figures::FigureOptions small;  small.width_px = 480;      // or other sizes
//   std::string scatter = figures::ScatterFigure(view, "motorp", "vdscale", small).value();
//
// A running study: StudyViewFromEvents(study, events_so_far), or keep one view
// and call AppendEvent for each new event (O(1) per event).
//
// Output contract (every figure)
//   * One `<svg xmlns="http://www.w3.org/2000/svg" ...>` element, well-formed
//     XML (text escaped), no external reference, no script, fixed size
//     (FigureOptions width_px x height_px, viewBox the same).
//   * Deterministic: the same input gives the same bytes (numbers with fixed
//     decimals: coordinates 2, data attributes ShortestDouble; no clock, no
//     locale, no hash order).
//   * The root carries `class="figure" data-figure="NAME"` (the names below),
//     `data-points="N"` (data elements drawn) and `data-total="M"` (data
//     elements in the input; M > N when downsampled, and the chart then says
//     "N of M shown"). The data elements counted: evaluation points
//     (`.pt`, history, scatter, slice), polylines (parallel), iteration
//     points (iterations), bars (effects), contour lines (contour,
//     contour-doh: N = M = lines drawn), front and sweep points
//     (pareto-front), path vertices (cycle, design), operating points
//     (engine-map).
//   * A `<title>` and a visible title, axis labels with units.
//   * Data elements carry stable classes, so that a browser test can count
//     them: each series is `<g class="series" data-series="ID">`; a point is
//     `<circle class="pt" ...>`, an infeasible one `class="pt infeasible"`
//     (drawn as a hollow red ring); the marked optimum is `class="marker
//     optimum"` (a black ring), the baseline `class="marker baseline"` (a
//     grey square), so that `.pt` counts the evaluations only; a line is
//     `<path class="line" ...>`; a bar `<rect class="bar" ...>`; a contour
//     line `<path class="contour" data-level="V">`; a heat cell
//     `<rect class="cell" ...>`; a parallel-coordinates polyline
//     `<polyline class="pc" ...>` (`class="pc infeasible"`).
//   * When there is nothing to draw (no evaluation yet, no response surface,
//     no trajectory) the figure is still a valid SVG with its title, axes
//     and a message ("no feasible evaluation yet"), data-points="0".
//
// Thread safety: pure functions of their inputs; any number of threads may
// call them concurrently. A StudyView is a plain value (not synchronized).
#ifndef HEVSIZE_FIGURES_FIGURES_H_
#define HEVSIZE_FIGURES_FIGURES_H_

#include <cstdint>
#include <string>
#include <vector>

#include "engine/common/status.h"
#include "engine/cycle/drive_cycle.h"
#include "hevsize/v1/design.pb.h"
#include "hevsize/v1/sizing_service.pb.h"

namespace hevsize::figures {

// ---------------------------------------------------------------------------
// Options

struct FigureOptions {
  double width_px = 640;   // [160, 4000]
  double height_px = 400;  // [120, 4000]
  // Data elements (points, polylines) drawn at most per figure, [10, 1e6].
  // Beyond it the input is downsampled deterministically (SamplePoints).
  int max_points = 2000;
  // Contour and heat-map grid resolution per axis, [5, 400].
  int grid = 41;
  // Contour levels (iso lines) of contour figures, [2, 50].
  int contour_levels = 12;
};

// OK, or INVALID_ARGUMENT naming the field and its range
// ("FigureOptions.width_px = 50 is outside [160, 4000]").
Status ValidateFigureOptions(const FigureOptions& o);

// ---------------------------------------------------------------------------
// The study input: one type for a finished and a running study

struct StudyView {
  std::string id;
  std::string name;  // spec.name
  hevsize::v1::StudyState state = hevsize::v1::STUDY_STATE_UNSPECIFIED;
  hevsize::v1::StudyKind kind = hevsize::v1::STUDY_KIND_SIZING;
  hevsize::v1::StudySpec spec;          // the server's spec: bounds of every variable filled in
  hevsize::v1::StudyProgress progress;  // the latest known
  bool finished = false;                // a result is present (StudyViewFromStudy with result)

  // Every design looked at, in evaluation order (StudyPoint.index = position).
  // From a running study's events: status, feasible, performance_ok,
  // l_per_100km, fuel_g, design, violations, and phase/iteration from the
  // event's progress; scaled_constraints is empty there.
  std::vector<hevsize::v1::StudyPoint> evaluations;
  // Optimizer iterations. From events: one per TYPE_ITERATION event with
  // iteration, best_objective (progress.best_objective, 0 without a best)
  // and evaluations (progress.done); objective and max_violation are not in
  // the events, so `iterations_complete` is false and the figure draws the
  // best only.
  std::vector<hevsize::v1::OptimizerIteration> iterations;
  bool iterations_complete = false;

  // Finished studies only (empty / unset while running).
  bool has_response_surface = false;
  hevsize::v1::ResponseSurface response_surface;
  std::vector<hevsize::v1::Table3Row> table3;
  bool has_baseline = false;
  hevsize::v1::DesignEvaluation baseline;
  bool has_optimum = false;
  hevsize::v1::DesignEvaluation optimum;
  double improvement_percent = 0;
  bool has_pareto = false;  // STUDY_KIND_PARETO with a front
  hevsize::v1::ParetoFront pareto;

  std::int64_t last_sequence = 0;  // of the events applied (StudyViewFromEvents / AppendEvent)
  // Finished studies only: how it ended, the multi-start's starts, the
  // near-optimal set and the run's warnings (StudyResult).
  hevsize::v1::StudyTermination termination = hevsize::v1::STUDY_TERMINATION_UNSPECIFIED;
  std::vector<hevsize::v1::StudyStart> starts;
  hevsize::v1::NearOptimalSet near_optimal;
  std::vector<std::string> warnings;
};

// A finished study (GetStudy with result) or any study without a result
// (then only spec/state/progress are set and evaluations is empty).
StudyView StudyViewFromStudy(const hevsize::v1::Study& study);

// A running (or any) study from its events so far: `study` gives id, spec,
// state; `events` in sequence order (WatchStudy / the store). Events with a
// sequence <= the view's last_sequence are skipped (a resumed stream may
// repeat some), so the result has no duplicates.
StudyView StudyViewFromEvents(const hevsize::v1::Study& study, const std::vector<hevsize::v1::StudyEvent>& events);

// Applies one event (skipped when event.sequence() <= view->last_sequence).
// TYPE_EVALUATION appends a point; TYPE_ITERATION an iteration; every event
// updates progress; TYPE_FINISHED sets state. Never sets `finished` (the
// result comes only from GetStudy).
void AppendEvent(const hevsize::v1::StudyEvent& event, StudyView* view);

// The point of one stored evaluation row (ListEvaluations), index `index`,
// phase and iteration unspecified: for building a view from pages of rows.
hevsize::v1::StudyPoint PointFromEvaluation(const hevsize::v1::DesignEvaluation& e, int index);

// ---------------------------------------------------------------------------
// Downsampling (used by every study figure; public for tests and captions)

// Which of `points` a figure draws when there are more than `max_points`:
// every feasible point that improved the best-so-far objective (in order),
// the first and the last point, and then a deterministic, evenly spread
// sample of the rest (the floor(j * rest / room)-th of the remaining points,
// j = 0 .. room-1, room = max_points - kept) so that exactly max_points are
// kept. Returns indices into `points`, ascending, without duplicates; all
// indices when points.size() <= max_points. If the improving points alone
// exceed max_points they are themselves stride-sampled (the last kept).
std::vector<int> SamplePoints(const std::vector<hevsize::v1::StudyPoint>& points, int max_points);

// ---------------------------------------------------------------------------
// Study figures (data-figure names in quotes). Figures over named variables
// return INVALID_ARGUMENT naming the argument for an unknown variable name
// (the 8 names of design.proto) or invalid options; the others cannot fail
// beyond options, which they HEVSIZE_CHECK (validate user-given options first).

// "history": the objective [L/100 km] of every evaluation by evaluation
// index (feasible: dots, series "feasible"; infeasible: rings at the top
// edge, series "infeasible", their objective is unset) and the best-so-far
// step line (series "best"). Optuna's optimization history.
std::string HistoryFigure(const StudyView& view, const FigureOptions& options = {});

// "scatter": the evaluations over two variables (x_var, y_var, e.g. "motorp",
// "vdscale"; axes over the spec's bounds), coloured by objective (feasible)
// or marked infeasible; series "doe" (DOE phase, and baseline/final check),
// "optimizer" (optimizer phase), the optimum marked.
StatusOr<std::string> ScatterFigure(const StudyView& view, const std::string& x_var, const std::string& y_var,
                                    const FigureOptions& options = {});

// "parallel": parallel coordinates over the 8 variables (each axis over the
// spec's bounds; fixed variables are a single tick) plus the objective axis;
// one polyline per evaluation, coloured by objective, infeasible red-dashed
// (class "pc infeasible", they end at the objective axis's top).
std::string ParallelCoordinatesFigure(const StudyView& view, const FigureOptions& options = {});

// "slice": the objective of feasible evaluations against one variable
// (optuna's slice plot), infeasible ones as rings on the top edge.
StatusOr<std::string> SliceFigure(const StudyView& view, const std::string& var, const FigureOptions& options = {});

// "iterations": per optimizer iteration the step's objective (series
// "objective"), the best so far ("best"), both L/100 km on the left axis,
// and the step's max scaled violation ("violation", right axis, -). The
// objective axis stops at 1.25 x the largest best: penalized steps above it
// are rings on the top edge (class "pt clipped", data-value the objective).
// A running view (iterations_complete false) draws "best" only.
std::string IterationsFigure(const StudyView& view, const FigureOptions& options = {});

// "effects": the paper's Figure 5, the Pareto chart of standardized
// effects: ResponseSurface.pareto as horizontal bars of effect_percent by
// |coefficient| descending (the top `max_terms`, [1, 45], the rest summed
// in one "other" bar), the sign shown by colour, the cumulative percentage
// as a line. Data elements: `<rect class="bar" data-term="NAME">`.
std::string EffectsParetoFigure(const StudyView& view, int max_terms = 15, const FigureOptions& options = {});

// "contour": the response surface of the objective over two free variables
// (paper Figure 6: x "motorp", y "vdscale"), the other free variables at the
// optimum's normalized value (z = 2 (x - lo)/(hi - lo) - 1 on the spec's
// bounds; without an optimum the best feasible evaluation, else z = 0): colour
// bands (the grid x grid values binned by the levels, equal neighbours of a
// row merged into one `rect.cell`), iso lines by marching squares at
// contour_levels levels (ContourLevels),
// the optimum marked, the evaluated designs as small dots. A fixed
// variable or one the surface does not contain is INVALID_ARGUMENT naming it.
StatusOr<std::string> ResponseContourFigure(const StudyView& view, const std::string& x_var,
                                            const std::string& y_var, const FigureOptions& options = {});

// "contour-doh": the paper's Figure 7, fuel over the final drive i0 (x) and
// the degree of hybridization DOH (y). DOH is not a design variable: it is
// x_h = P_m/(P_e + P_m) with P_m = min(94 kW motorp, Mt Ms) and
// P_e = 155 kW vdscale (model spec section 7; the engine's
// DegreeOfHybridization and its inverse in motorp, MotorpForDegreeOfHybridization,
// engine/powertrain/powertrain.h). The figure varies DOH through
// motorp at the optimum's vdscale, mot_tor and mot_spd (P_m = DOH P_e/(1 -
// DOH), motorp = P_m / 94 kW), so the y range is the DOH that motorp's
// bounds allow there; points where min(Mp, Mt Ms) caps the motor power (the
// motor's torque x speed bind) are left blank. Needs i0 and motorp free in
// the surface (else INVALID_ARGUMENT naming the fixed one).
StatusOr<std::string> DohContourFigure(const StudyView& view, const FigureOptions& options = {});

// "pareto-front": the fuel-cost front of a STUDY_KIND_PARETO study: retail
// cost [$] (x) against L/100 km (y), front points joined (series "front"),
// dominated or infeasible sweep points as rings ("sweep"; class "pt sweep
// stalled" in red for a run that stalled), the front's gaps (ParetoFront.gaps,
// cost stretches no run explored) as shaded bands (series "gaps", class
// "gap"), the TCO optimum marked (class "marker optimum"). Without a front:
// the message of the front.
std::string ParetoFrontFigure(const StudyView& view, const FigureOptions& options = {});

// "pareto-tco": the TCO of each front point as a stacked bar at its retail
// cost [$] (x), from 0 (y, [$]): retail (class "retail"), lifetime fuel cost
// ("fuel") and the net pack replacements of model spec section 13.2
// ("replacement", orange; "credit", green, downwards, when the pack outlives
// the truck), the TCO as a black tick ("tco"); each bar a <g class="bar">
// with data-retail, data-fuel, data-replacement, data-tco, data-life-km; the
// TCO optimum marked. Without a front: the message of the front.
std::string ParetoTcoFigure(const StudyView& view, const FigureOptions& options = {});

// Table 3 as an HTML <table class="table3">: a caption naming the objective
// and its unit with the fuel and TCO changes (api::Table3HeadingFromProto),
// a <tr class="group"> before each group, one <tr class="row"
// data-name="NAME" data-group="GROUP"> per row of view.table3 (label, unit,
// baseline, optimum, change in %, bound, scale baseline -> optimum), a
// marker as <span class="marker" data-marker="active"> after its value, a
// missing value as its marker alone ("infeasible"); then why the baseline or
// optimum is infeasible as <p class="table3-note">. Values with the row's
// decimals (report::Table3Value), text escaped. An empty table3 gives a
// table with one row saying "no result yet".
std::string Table3Html(const StudyView& view);

// The battery wear of the baseline and the optimum (model spec section 13,
// hevsize-2027) as an HTML <table class="wear">: one <tr class="row"
// data-name="NAME"> per figure (battery_life_km, battery_life_years,
// battery_damage_per_100km [%], peak_c_rate, rms_c_rate,
// equivalent_full_cycles, battery_replacements, replacement_cost_usd,
// replacement_credit_usd, replacement_net_usd), baseline beside optimum, "-"
// where a design has none. "<p class="wear empty">" when neither has wear.
std::string WearTableHtml(const StudyView& view);
// A Pareto study's front as an HTML <table class="pareto-front">: per point
// its retail cost, L/100 km, fuel cost, net pack replacements, TCO [$] and
// pack life [km, years], the TCO optimum's row of class "row best".
std::string ParetoFrontTableHtml(const StudyView& view);

// ---------------------------------------------------------------------------
// The robustness of the answer (figures/near_optimal_figures.cc)

// "near-optimal": one row per free variable, each over its study bounds
// (normalized to a common axis, the bounds' values as labels): the grey
// track of the bounds, the set's range (`<rect class="bar">`, blue; orange
// when its sensitivity is zero, grey-blue when below the grid error), the
// optimum (`marker optimum`) and the recommended design (a green diamond,
// class "marker recommended"). data-points = the variables drawn.
std::string NearOptimalFigure(const StudyView& view, const FigureOptions& options = {});
// The near-optimal set as an HTML <table class="near-optimal">: per free
// variable its bounds, its range over the set, its value in the optimum and
// in the recommended design, its sensitivity and flag ("no effect: its value
// is arbitrary", "below the grid error"); a caption with the band (members,
// tolerance and threshold in the objective's unit). "no near-optimal set"
// when the study has none.
std::string NearOptimalTableHtml(const StudyView& view);
// The multi-start as an HTML <table class="starts">: each start's start and
// end objective, termination, steps, new designs, the answer's start marked.
std::string StartsTableHtml(const StudyView& view);
// The run's warnings as an HTML <ul class="warnings"> (identical messages
// once, with a count); "no warnings" when there are none.
std::string WarningsHtml(const StudyView& view);

// ---------------------------------------------------------------------------
// One study figure by name (for URLs such as /figures/NAME.svg)

// The arguments of the figures over named variables; the defaults are the
// paper's Fig. 6 axes.
struct StudyFigureArgs {
  std::string x = "motorp";  // scatter, contour: x variable; slice: the variable
  std::string y = "vdscale";  // scatter, contour: y variable
  int max_terms = 15;         // effects, [1, 45]
};

// The names StudyFigure draws: "history", "scatter", "parallel", "slice",
// "iterations", "effects", "contour", "contour-doh", "pareto-front",
// "pareto-tco", "near-optimal".
const std::vector<std::string>& StudyFigureNames();

// The figure `name` of `view`: NOT_FOUND naming it and the known names for
// an unknown name; INVALID_ARGUMENT for bad options or arguments (as the
// figure functions above; max_terms outside [1, 45] names the field).
StatusOr<std::string> StudyFigure(const StudyView& view, const std::string& name, const StudyFigureArgs& args = {},
                                  const FigureOptions& options = {});

// ---------------------------------------------------------------------------
// Cycle and design figures

// A drive cycle's samples: time [s], speed [m/s] and optionally grade
// (rise/run, empty when unknown).
struct CycleTrace {
  std::string name;
  std::vector<double> time_s;
  std::vector<double> speed_mps;
  std::vector<double> grade;  // empty or time_s.size() entries
};

// The cycle the trajectory drove (speed only; the trajectory has no grade).
CycleTrace CycleTraceFromTrajectory(const std::string& name,
                                    const google::protobuf::RepeatedPtrField<hevsize::v1::TrajectoryPoint>& trajectory);

// The samples of an engine drive cycle (engine::BuiltinUrbanDeliveryCycle(),
// engine::ReadCycleCsv), grade included.
CycleTrace CycleTraceFromDriveCycle(const engine::DriveCycle& cycle);

// "cycle": paper Figure 4, speed [km/h] over time [s] (series "speed"), and
// grade [%] on a right axis when known (series "grade"). Long cycles are
// drawn with every sample up to max_points, then min/max per pixel column
// (the envelope keeps the peaks).
std::string DriveCycleFigure(const CycleTrace& cycle, const FigureOptions& options = {});

// "design": Figures 8-11 style, one design's trajectory in five stacked
// panels sharing the time axis (labelled on the lowest): speed [km/h], SOC
// [-], gear [-], engine torque [N m], motor torque [N m] (series "speed", "soc", "gear",
// "engine_torque", "motor_torque"). `title` names the design (e.g.
// "optimum"). options.height_px is the whole figure (default 400 is raised
// to 5 x 110 px).
std::string DesignTimeSeriesFigure(const std::string& title,
                                   const google::protobuf::RepeatedPtrField<hevsize::v1::TrajectoryPoint>& trajectory,
                                   const FigureOptions& options = {});

// "engine-map": the engine operating points of a trajectory on the fuel map
// of the design's scaled engine (engine::WillansEngine of `model`'s profile
// with the design's vdscale and sscale): BSFC [g/kWh] contours (marching
// squares on grid x grid over idle..max speed and 0..full-load torque) below
// the full-load curve, the full-load curve itself (series "full-load"), and
// one dot per stage with the engine on and positive torque (series
// "operating", every k-th of them beyond max_points, k = ceil(n/max_points);
// coloured by fuel rate). INVALID_ARGUMENT naming the field for an invalid design or model
// selection (api::DesignFromProto / ModelFromProto).
StatusOr<std::string> EngineMapFigure(const std::string& title, const hevsize::v1::DesignVariables& design,
                                      const hevsize::v1::ModelSelection& model,
                                      const google::protobuf::RepeatedPtrField<hevsize::v1::TrajectoryPoint>& trajectory,
                                      const FigureOptions& options = {});

}  // namespace hevsize::figures

#endif  // HEVSIZE_FIGURES_FIGURES_H_
