// Copyright 2026 The hevsize Authors.
#include "client/report.h"

#include "api/convert.h"
#include "client/render.h"
#include "engine/common/format.h"
#include "engine/common/version.h"
#include "engine/cycle/builtin_cycle.h"
#include "engine/powertrain/design_variables.h"
#include "engine/report/table3.h"
#include "figures/figures.h"
#include "figures/report_page.h"

namespace hevsize::client {

namespace v1 = hevsize::v1;

namespace {

std::string TerminationText(v1::StudyTermination t) {
  std::string s = v1::StudyTermination_Name(t);
  const std::string prefix = "STUDY_TERMINATION_";
  if (s.rfind(prefix, 0) == 0) s.erase(0, prefix.size());
  return s.empty() ? "-" : s;
}

std::vector<std::string> FreeVariables(const v1::Study& study) {
  std::vector<std::string> out;
  if (study.has_result() && study.result().free_variables_size() > 0) {
    out.assign(study.result().free_variables().begin(), study.result().free_variables().end());
    return out;
  }
  for (const engine::DesignVariableInfo& info : engine::DesignVariableInfos()) {
    const std::string name = info.name;
    bool fixed = false;
    for (const v1::VariableSpec& v : study.spec().variables()) {
      if (v.name() == name && v.fixed()) fixed = true;
    }
    if (!fixed) out.push_back(name);
  }
  return out;
}

}  // namespace


Status CheckReportable(const v1::Study& study) {
  const std::string state = StateName(study.state());
  if (!IsFinished(study.state())) {
    return FailedPreconditionError("study " + study.id() + " is " + state +
                                   ": a report needs a finished study (SUCCEEDED, FAILED or CANCELLED); follow it "
                                   "with `hevsize watch " + study.id() + "` or on the dashboard, then report it");
  }
  if (!study.has_result()) {
    return FailedPreconditionError("study " + study.id() + " is " + state + " without a stored result (" +
                                   (study.message().empty() ? std::string("no message") : study.message()) +
                                   "): there is nothing to draw");
  }
  return OkStatus();
}

StatusOr<std::vector<ReportFile>> BuildReport(const v1::Study& study, const std::vector<v1::DesignEvaluation>& evaluations,
                                              const std::vector<ReportDesign>& designs, const ReportOptions& options,
                                              std::vector<std::string>* notes) {
  HEVSIZE_RETURN_IF_ERROR(CheckReportable(study));
  figures::FigureOptions fo;
  fo.max_points = options.max_points;
  HEVSIZE_RETURN_IF_ERROR(figures::ValidateFigureOptions(fo));
  figures::StudyView view = figures::StudyViewFromStudy(study);
  bool from_rows = false;
  if (view.evaluations.empty() && !evaluations.empty()) {
    for (std::size_t k = 0; k < evaluations.size(); ++k) {
      view.evaluations.push_back(figures::PointFromEvaluation(evaluations[k], static_cast<int>(k)));
    }
    from_rows = true;
  }

  std::vector<ReportFile> files;
  figures::ReportPage page;
  page.title = "hevsize study " + study.id() + (study.spec().name().empty() ? "" : " (" + study.spec().name() + ")");
  auto skip = [&](const std::string& id, const std::string& title, const std::string& why) {
    notes->push_back(id + ": " + why);
    page.sections.push_back({id, title, "not drawn: " + why, ""});
  };
  auto add = [&](const std::string& id, const std::string& title, const std::string& caption,
                 const StatusOr<std::string>& svg) {
    if (!svg.ok()) {
      skip(id, title, svg.status().message());
      return;
    }
    files.push_back({id + ".svg", *svg});
    page.sections.push_back({id, title, caption, *svg});
  };

  // Facts.
  std::string cycles;
  for (const v1::CycleRef& c : study.spec().cycles()) {
    cycles += (cycles.empty() ? "" : ", ") + c.name() + (c.weight() != 0 && c.weight() != 1 ? ":" + ShortestDouble(c.weight()) : "");
  }
  if (cycles.empty()) cycles = "builtin";
  const v1::StudyResult& r = study.result();
  page.facts = {{"study", study.id()},
                {"name", study.spec().name()},
                {"state", StateName(study.state())},
                {"termination", TerminationText(study.termination())},
                {"message", study.message()},
                {"created", FormatUnixTime(study.created_unix_s())},
                {"finished", FormatUnixTime(study.finished_unix_s())},
                {"model profile", study.spec().model().profile().empty() ? engine::kDefaultProfile : study.spec().model().profile()},
                {"cycles", cycles},
                {"evaluations", std::to_string(view.evaluations.size()) +
                                    (from_rows ? " (stored rows: the result holds none)" : "")}};
  const engine::StudyObjective objective = api::ObjectiveFromProto(study.spec().objective());
  page.facts.push_back({"objective", std::string(report::ObjectiveLabel(objective)) + " [" +
                                         report::ObjectiveUnit(objective) + "]"});
  if (view.has_baseline || view.has_optimum) {
    const api::Table3Heading h = api::Table3HeadingFromProto(study.spec().objective(), view.has_baseline,
                                                             view.baseline, view.has_optimum, view.optimum);
    page.facts.push_back({"change", h.change});
    for (const std::string& note : h.notes) page.facts.push_back({"note", note});
  }
  if (r.wall_s() > 0) page.facts.push_back({"study wall time", FixedDouble(r.wall_s(), 1) + " s (as stored)"});

  // The drive cycle (Fig. 4): the built-in cycle with its grade, else the
  // speed the baseline's trajectory drove.
  const std::string first_cycle = study.spec().cycles_size() > 0 ? study.spec().cycles(0).name() : "builtin";
  if (first_cycle == "builtin") {
    add("cycle", "Drive cycle (Fig. 4)", "Speed and grade of the built-in urban delivery cycle over time; the paper's "
        "Fig. 4 shows its Chinese city bus cycle the same way.",
        figures::DriveCycleFigure(figures::CycleTraceFromDriveCycle(engine::BuiltinUrbanDeliveryCycle()), fo));
  } else {
    const ReportDesign* d = designs.empty() ? nullptr : &designs.front();
    if (d != nullptr && d->evaluation.trajectory_size() > 0) {
      add("cycle", "Drive cycle (Fig. 4)",
          "Speed of cycle " + first_cycle + " over time, as the " + d->name +
              " drove it (the trajectory has no grade; the achievable trace where the truck lags).",
          figures::DriveCycleFigure(figures::CycleTraceFromTrajectory(first_cycle, d->evaluation.trajectory()), fo));
    } else {
      skip("cycle", "Drive cycle (Fig. 4)", "no trajectory of cycle " + first_cycle + " was fetched");
    }
  }

  add("history", "Objective by evaluation", "Each evaluation's objective (feasible: dots; infeasible: red rings on "
      "the top edge) and the best so far: optuna's optimization history.",
      figures::HistoryFigure(view, fo));
  add("scatter", "DOE and optimizer designs: " + options.scatter_x + " x " + options.scatter_y,
      "The designs over two variables, coloured by fuel; infeasible designs as red rings, the optimum circled, the "
      "baseline as a square.",
      figures::ScatterFigure(view, options.scatter_x, options.scatter_y, fo));
  add("parallel", "Parallel coordinates", "Every design across the 8 variables and its objective; infeasible designs "
      "dashed red, ending at the top of the objective axis.",
      figures::ParallelCoordinatesFigure(view, fo));
  for (const std::string& var : FreeVariables(study)) {
    add("slice-" + var, "Slice: objective against " + var, "Feasible objectives against " + var +
        " (optuna's slice plot); infeasible designs on the top edge.",
        figures::SliceFigure(view, var, fo));
  }
  add("iterations", "SQP iterations", "Per optimizer iteration: the step's objective, the best so far and the "
      "step's largest scaled constraint violation (right axis).",
      figures::IterationsFigure(view, fo));
  add("effects", "Pareto chart of standardized effects (Fig. 5)",
      "The response surface's terms by |coefficient| in normalized variables, as a share of the sum: the paper's "
      "Fig. 5 (red raises fuel, blue lowers it).",
      figures::EffectsParetoFigure(view, 15, fo));
  add("contour", "Fuel over " + options.contour_x + " x " + options.contour_y + " (Fig. 6)",
      "The fitted response surface of fuel over two variables, the others at the optimum; the paper's Fig. 6 is "
      "motor power x engine size. Dots: the evaluated designs (projected).",
      figures::ResponseContourFigure(view, options.contour_x, options.contour_y, fo));
  add("contour-doh", "Fuel over final drive x DOH (Fig. 7)",
      "The paper's Fig. 7: DOH = Pm/(Pe + Pm) is not a design variable, so it is varied through motorp at the "
      "optimum's engine size and motor torque and speed; blank where the motor's torque x speed caps its power.",
      figures::DohContourFigure(view, fo));
  for (const char* name : {"baseline", "optimum"}) {
    const ReportDesign* d = nullptr;
    for (const ReportDesign& x : designs) {
      if (x.name == name) d = &x;
    }
    const std::string id = std::string("design-") + name;
    const std::string map_id = std::string("engine-map-") + name;
    if (d == nullptr || d->evaluation.trajectory_size() == 0) {
      const std::string why = d == nullptr ? "the " + std::string(name) + "'s trajectory was not fetched"
                                           : "the " + std::string(name) + " has no trajectory (status " +
                                                 EvaluationStatusName(d->evaluation.status()) + ")";
      skip(id, std::string("The ") + name + " over time (Figs. 8-11)", why);
      skip(map_id, std::string("Engine operating points of the ") + name, why);
      continue;
    }
    add(id, std::string("The ") + name + " over time (Figs. 8-11)",
        "Speed, SOC, gear, engine and motor torque of the DP's optimal control on " + first_cycle +
            ": the paper's Figs. 8-11 show gear shifts and operating points of two designs.",
        figures::DesignTimeSeriesFigure(name, d->evaluation.trajectory(), fo));
    add(map_id, std::string("Engine operating points of the ") + name,
        "The stages with the engine on, on the BSFC map of the design's scaled Willans engine (iso lines in g/kWh, "
        "the full-load curve in black), as the paper's Figs. 8-11 show two designs' operating points.",
        figures::EngineMapFigure(name, d->evaluation.design(), study.spec().model(), d->evaluation.trajectory(), fo));
  }
  if (view.kind == v1::STUDY_KIND_PARETO) {
    std::string caption = "Retail component cost against fuel: the non-dominated designs of the epsilon-constraint "
                          "sweep, the least-TCO design circled.";
    if (view.has_pareto) {
      const v1::ParetoCounts& c = view.pareto.counts();
      if (c.points_merged() > 0) {
        caption += " " + std::to_string(c.points_merged()) + " near-duplicate point" +
                   (c.points_merged() == 1 ? "" : "s") + " merged into a neighbour of less fuel.";
      }
      // docs/how-to/pareto-front.md#merged-points-and-gaps
      for (const v1::ParetoGap& g : view.pareto.gaps()) {
        caption += " Not explored (shaded): " + FixedDouble(g.from_usd(), 0) + " ... " + FixedDouble(g.to_usd(), 0) +
                   " $, " + g.reason() + ".";
      }
    }
    add("pareto-front", "Fuel-cost Pareto front", caption, figures::ParetoFrontFigure(view, fo));
    add("pareto-tco", "TCO along the front",
        "Each front point's TCO as a stacked bar at its retail cost: retail, discounted lifetime fuel and the net "
        "pack replacements (model spec section 13.2; a green credit when the pack outlives the truck); black tick: "
        "the TCO.",
        figures::ParetoTcoFigure(view, fo));
    page.sections.push_back({"pareto-front-table", "The front in numbers",
                             "Per front point: retail, fuel and replacement cost, TCO and the pack life.",
                             figures::ParetoFrontTableHtml(view)});
  }
  page.sections.push_back({"table3", "Table 3", "The baseline beside the optimum: the paper's Table 3.",
                           figures::Table3Html(view)});
  page.sections.push_back({"wear", "Battery wear",
                           "The pack's cycle wear and replacements of the baseline and the optimum (profile "
                           "hevsize-2027): life in km and in years of the mileage schedule, damage, C-rates, full "
                           "cycles per pack, and the replacements the TCO pays, net of the last pack's credit.",
                           figures::WearTableHtml(view)});
  add("near-optimal", "The near-optimal set",
      "Every feasible design within the model's resolution of the optimum: each variable's range over the set "
      "within its bounds, the optimum (ring) and the recommended, cheapest member (diamond); orange: the "
      "objective does not depend on the variable there.",
      figures::NearOptimalFigure(view, fo));
  page.sections.push_back({"near-optimal-table", "What the answer does not pin down",
                           "The near-optimal set in numbers: a variable with a wide range, no effect or an effect "
                           "below the grid error is not determined by this study.",
                           figures::NearOptimalTableHtml(view)});
  page.sections.push_back({"starts", "Multi-start", "Each optimizer start: where it began and where it ended.",
                           figures::StartsTableHtml(view)});
  page.sections.push_back({"warnings", "Warnings", "What the run found doubtful.", figures::WarningsHtml(view)});
  page.footer = std::string("hevsize ") + kVersion + " report; every figure is also a file NAME.svg beside this page.";
  files.insert(files.begin(), {"index.html", figures::ReportHtml(page)});
  return files;
}

}  // namespace hevsize::client
