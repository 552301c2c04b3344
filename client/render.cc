// Copyright 2026 The hevsize Authors.
#include "client/render.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <ctime>

#include "api/convert.h"
#include "api/display.h"
#include "engine/common/format.h"
#include "engine/common/status.h"
#include "engine/powertrain/design_variables.h"
#include "engine/report/table3.h"

namespace hevsize::client {

namespace v1 = hevsize::v1;

namespace {

std::string Printf(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string Printf(const char* format, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, format);
  std::vsnprintf(buf, sizeof(buf), format, ap);
  va_end(ap);
  return buf;
}



std::string Sig4(double v) { return Printf("%.4g", v); }

// The enum name without its prefix ("STUDY_STATE_RUNNING" -> "RUNNING"), or
// the number for a value this build does not know.
std::string StripPrefix(const std::string& name, std::string_view prefix, int value) {
  if (name.empty()) return std::to_string(value);
  if (name.compare(0, prefix.size(), prefix) == 0) return name.substr(prefix.size());
  return name;
}


// A constraint value: 4 significant digits; the converter sends 1e300 for an
// unreachable one (e.g. a 0-50 mph time when 50 mph is never reached).
std::string ConstraintNumber(double v) { return std::abs(v) >= 1e299 ? "unreachable" : Sig4(v); }

}  // namespace

std::string FormatUnixTime(double unix_s) {
  if (!(unix_s > 0) || !std::isfinite(unix_s)) return "-";
  const std::time_t t = static_cast<std::time_t>(unix_s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%MZ", &tm);
  return buf;
}

// Left- / right-aligned in `width` columns (never cut).
std::string PadRight(std::string s, size_t width) {
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}
std::string PadLeft(std::string s, size_t width) {
  if (s.size() < width) s.insert(0, width - s.size(), ' ');
  return s;
}

std::string OneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return api::DisplayString(s, kMaxShownBytes);
}

std::string Untrusted(const std::string& s) { return api::DisplayString(s, kMaxShownNameBytes); }

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  const long long t = std::llround(seconds);
  if (t < 60) return std::to_string(t) + "s";
  if (t < 3600) return Printf("%lldm%02llds", t / 60, t % 60);
  return Printf("%lldh%02lldm", t / 3600, (t % 3600) / 60);
}

std::string StateName(v1::StudyState s) { return StripPrefix(v1::StudyState_Name(s), "STUDY_STATE_", s); }
std::string PhaseName(v1::StudyPhase p) { return StripPrefix(v1::StudyPhase_Name(p), "STUDY_PHASE_", p); }
std::string EvaluationStatusName(v1::EvaluationStatus s) {
  return StripPrefix(v1::EvaluationStatus_Name(s), "EVALUATION_STATUS_", s);
}


namespace {

// "baseline", "DOE", "optimizer 3", "final check", or "" when unknown.
std::string PhaseLabel(const v1::StudyProgress& p) {
  switch (p.phase()) {
    case v1::STUDY_PHASE_BASELINE: return "baseline";
    case v1::STUDY_PHASE_DOE: return "DOE";
    case v1::STUDY_PHASE_OPTIMIZER: return "optimizer " + std::to_string(p.iteration());
    case v1::STUDY_PHASE_FINAL_CHECK: return "final check";
    default: return "starting";
  }
}

}  // namespace

namespace {

// "fuel 17.938 L/100 km" or "TCO 86 780 $": the study's objective at its best design.
std::string BestObjectiveText(const v1::StudyProgress& p) {
  const engine::StudyObjective o = api::ObjectiveFromProto(p.objective());
  // A server without best_objective (objective_unit unset) reports the fuel only.
  const double best = p.objective_unit().empty() ? p.best_l_per_100km() : p.best_objective();
  if (o == engine::StudyObjective::kTco && best <= 0) return "TCO -- $";
  return std::string(report::ObjectiveLabel(o)) + " " + report::FormatObjective(o, best);
}

}  // namespace

bool IsFinished(v1::StudyState s) {
  return s == v1::STUDY_STATE_SUCCEEDED || s == v1::STUDY_STATE_FAILED || s == v1::STUDY_STATE_CANCELLED;
}

std::string FormatProgressLine(const v1::StudyProgress& p, v1::StudyState state) {
  constexpr int kBarWidth = 16;
  if (state == v1::STUDY_STATE_QUEUED) return "queued";
  const std::string label = IsFinished(state) ? StateName(state) : PhaseLabel(p);
  const int done = std::max(0, p.done());
  const int planned = std::max(0, p.planned());
  int filled = 0;
  if (planned > 0) {
    filled = static_cast<int>(std::lround(static_cast<double>(kBarWidth) * std::min(done, planned) / planned));
  } else if (IsFinished(state)) {
    filled = kBarWidth;
  }
  std::string line = PadRight(label, 12) + "[" + std::string(static_cast<size_t>(filled), '#') +
                     std::string(static_cast<size_t>(kBarWidth - filled), '-') + "] " +
                     PadLeft(std::to_string(done), 4) + "/" + PadRight(std::to_string(planned), 4);
  // At most 80 columns: a fuel study's best without its label ("best 28.930 L/100 km").
  std::string best = p.has_best() ? BestObjectiveText(p) : "--";
  if (best.rfind("fuel ", 0) == 0) best.erase(0, 5);
  line += "  best " + best;
  if (IsFinished(state)) {
    line += "  in " + FormatDuration(p.elapsed_s());
  } else {
    line += "  ETA " + (done > 0 ? FormatDuration(p.remaining_s()) : std::string("--"));
  }
  return line;
}

std::string CompactDesign(const v1::DesignVariables& d) {
  const auto v = api::DesignArrayFromProto(d);
  std::string out;
  for (int i = 0; i < engine::kNumDesignVariables; ++i) {
    if (i > 0) out += ',';
    out += std::string(engine::DesignVariableInfos()[static_cast<size_t>(i)].name) + "=" + Sig4(v[static_cast<size_t>(i)]);
  }
  return out;
}

std::string ComparisonTable(const v1::Study& study) {
  api::Table3Heading h = api::Table3HeadingFromProto(study.spec().objective(), study.has_baseline(), study.baseline(),
                                                     study.has_optimum(), study.optimum());
  for (std::string& n : h.notes) n = OneLine(n);  // the server's violations and messages
  std::vector<report::Table3Line> lines;
  for (const v1::Table3Row& row : study.result().table3()) {
    report::Table3Line l = api::Table3LineFromProto(row);
    for (std::string* text : {&l.label, &l.unit, &l.bound, &l.baseline_marker, &l.optimum_marker}) {
      *text = Untrusted(*text);
    }
    lines.push_back(std::move(l));
  }
  if (lines.empty()) return h.title + "\n  " + h.change + "\n";  // a summary view: no rows
  return report::Table3Text(lines, h.title + "\n  " + h.change, h.notes);
}

std::string ParetoFrontText(const v1::ParetoFront& f) {
  std::string out = "Pareto front (fuel vs retail component cost): " + OneLine(f.message()) + "\n";
  if (f.front_size() == 0) return out;
  out += "  " + PadLeft("#", 3) + PadLeft("retail $", 10) + PadLeft("L/100 km", 10) + PadLeft("TCO $", 10) +
         PadLeft("pack km", 10) + "  design (" + engine::DesignVariableNames(" ") + "); binding\n";
  for (int i = 0; i < f.front_size(); ++i) {
    const v1::ParetoPoint& p = f.front(i);
    std::string binding;
    for (int b = 0; b < p.binding_size(); ++b) binding += (b ? ", " : "") + OneLine(p.binding(b));
    out += "  " + PadLeft(std::to_string(i), 3) + PadLeft(FixedDouble(p.retail_cost_usd(), 0), 10) +
           PadLeft(FixedDouble(p.l_per_100km(), 4), 10) + PadLeft(FixedDouble(p.tco_usd(), 0), 10) +
           PadLeft(p.battery_life_km() > 0 ? FixedDouble(p.battery_life_km(), 0) : std::string("--"), 10) + "  " +
           CompactDesign(p.design()) + (binding.empty() ? "" : "; " + binding) +
           (p.run_outcome() == v1::PARETO_RUN_OUTCOME_STALLED ? "  (its run stalled)" : "") +
           (p.tco_optimal() ? "  <- TCO optimum" : "") + "\n";
  }
  // docs/how-to/pareto-front.md#merged-points-and-gaps
  for (const v1::ParetoGap& g : f.gaps()) {
    out += "  gap " + FixedDouble(g.from_usd(), 0) + " ... " + FixedDouble(g.to_usd(), 0) + " $: " + OneLine(g.reason()) +
           "; the front is not explored there\n";
  }
  const v1::ParetoCounts& c = f.counts();
  out += "  evaluations " + std::to_string(c.evaluated()) + ", DP runs " + std::to_string(c.dp_runs()) + " (" +
         std::to_string(c.cache_hits()) + " cache hits), reused " + std::to_string(c.repeated()) + ", points dropped " +
         std::to_string(c.points_dominated()) + " dominated + " + std::to_string(c.points_merged()) + " merged + " +
         std::to_string(c.points_infeasible()) + " infeasible, " + std::to_string(c.points_stalled()) +
         " runs stalled, wall " + FixedDouble(f.wall_s(), 1) + " s\n";
  return out;
}

std::string StudyStatusText(const v1::Study& study) {
  const v1::StudyProgress& p = study.progress();
  auto line = [](const std::string& label, const std::string& value) { return PadRight(label, 13) + value + "\n"; };
  std::string out;
  out += line("study", Untrusted(study.id()) + (study.spec().name().empty() ? "" : "  (" + Untrusted(study.spec().name()) + ")"));
  out += line("state", StateName(study.state()));
  if (study.state() != v1::STUDY_STATE_QUEUED) {
    std::string phase = PhaseName(p.phase());
    if (p.phase() == v1::STUDY_PHASE_OPTIMIZER || p.iteration() > 0) {
      phase += ", iteration " + std::to_string(p.iteration());
    }
    out += line("phase", phase);
  }
  out += line("evaluations", std::to_string(p.done()) + " done of " + std::to_string(p.planned()) + " planned (" +
                                 std::to_string(p.cache_hits()) + " cache hits, " + std::to_string(p.computed()) +
                                 " computed, " + std::to_string(p.infeasible()) + " infeasible, " +
                                 std::to_string(p.failed()) + " failed)");
  if (p.has_best()) {
    std::string best = BestObjectiveText(p);
    if (p.objective() == v1::STUDY_OBJECTIVE_TCO) best += ", fuel " + FixedDouble(p.best_l_per_100km(), 3) + " L/100 km";
    out += line("best", best + "  " + CompactDesign(p.best_design()));
  } else {
    out += line("best", "-- (no feasible design yet)");
  }
  out += line("elapsed", FormatDuration(p.elapsed_s()));
  if (!IsFinished(study.state())) {
    out += line("ETA", p.done() > 0 ? FormatDuration(p.remaining_s()) : "--");
  }
  out += line("created", FormatUnixTime(study.created_unix_s()));
  if (study.finished_unix_s() > 0) out += line("finished", FormatUnixTime(study.finished_unix_s()));
  if (study.termination() != v1::STUDY_TERMINATION_UNSPECIFIED) {
    out += line("termination", v1::StudyTermination_Name(study.termination()).substr(sizeof("STUDY_TERMINATION_") - 1));
  }
  if (!study.message().empty()) out += line("message", OneLine(study.message()));
  if (IsFinished(study.state()) && (study.has_baseline() || study.result().table3_size() > 0)) {
    out += "\n" + ComparisonTable(study);
    for (const auto& [name, e] : {std::pair{"baseline", &study.baseline()}, std::pair{"optimum", &study.optimum()}}) {
      if (const std::string w = WearText(*e); !w.empty()) out += "  " + std::string(name) + " battery: " + w + "\n";
      if (const std::string r = ReplacementText(*e); !r.empty()) out += "  " + std::string(name) + " replacement: " + r + "\n";
    }
  }
  if (study.result().has_pareto()) out += "\n" + ParetoFrontText(study.result().pareto());
  return out;
}

std::string WearText(const v1::DesignEvaluation& e) {
  if (e.status() != v1::EVALUATION_STATUS_OPTIMAL || !e.has_wear()) return "";
  const v1::OutcomeWear& w = e.wear();
  std::string out = w.battery_life_km() > 0 ? "pack life " + FixedDouble(w.battery_life_km(), 0) + " km"
                                            : std::string("pack life unlimited (no cycle wears the pack)");
  if (w.battery_life_km() > 0 && e.has_replacement()) {
    out += " (" + FixedDouble(e.replacement().life_years(), 2) + " years)";
  }
  out += ", damage " + Sig4(100 * w.battery_damage_per_100km()) + " %/100 km, peak " + FixedDouble(w.peak_c_rate(), 2) +
         " C, RMS " + FixedDouble(w.rms_c_rate(), 2) + " C";
  if (w.battery_life_km() > 0) out += ", " + FixedDouble(api::PackLifeFullCycles(e), 0) + " full cycles per pack";
  return out;
}

std::string ReplacementText(const v1::DesignEvaluation& e) {
  if (e.status() != v1::EVALUATION_STATUS_OPTIMAL || !e.has_replacement()) return "";
  const v1::PackReplacement& r = e.replacement();
  std::string times;
  for (int i = 0; i < r.times_years_size(); ++i) times += (i ? ", " : "") + FixedDouble(r.times_years(i), 2);
  return std::to_string(r.replacements()) + (r.replacements() == 1 ? " replacement" : " replacements") +
         (times.empty() ? "" : " (at " + times + " years)") + ": " + FixedDouble(r.replacement_cost_usd(), 0) +
         " $, credit " + FixedDouble(r.credit_usd(), 0) + " $, net " + FixedDouble(r.net_usd(), 0) + " $";
}

std::string EvaluationText(const v1::DesignEvaluation& e) {
  auto line = [](const std::string& label, const std::string& value) { return PadRight(label, 13) + value + "\n"; };
  std::string out;
  out += line("design", CompactDesign(e.design()));
  out += line("status", EvaluationStatusName(e.status()));
  if (e.status() == v1::EVALUATION_STATUS_OPTIMAL) {
    out += line("fuel", FixedDouble(e.l_per_100km(), 3) + " L/100 km, " + FixedDouble(e.fuel_g(), 1) + " g");
  }
  if (!e.message().empty()) out += line("message", OneLine(e.message()));
  if (e.vehicle_mass_kg() > 0) {
    const v1::ComponentMass& m = e.component_mass();
    out += line("mass", FixedDouble(e.vehicle_mass_kg(), 1) + " kg (change: battery " + FixedDouble(m.battery_kg(), 1) +
                            ", motor " + FixedDouble(m.motor_kg(), 1) + ", inverter " + FixedDouble(m.inverter_kg(), 1) +
                            ", engine " + FixedDouble(m.engine_kg(), 1) + " kg)");
  }
  if (e.has_cost()) {
    const v1::ComponentCost& c = e.cost();
    std::string cost = FixedDouble(c.retail_usd(), 0) + " $ retail (battery " + FixedDouble(c.battery_usd(), 0) +
                       ", motor " + FixedDouble(c.motor_usd(), 0) + ", engine " + FixedDouble(c.engine_usd(), 0) + " $)";
    if (e.tco_usd() > 0) {
      cost += "; fuel " + FixedDouble(e.fuel_cost_usd(), 0) + " $";
      if (e.has_replacement()) cost += ", pack replacements " + FixedDouble(e.replacement().net_usd(), 0) + " $ (net)";
      cost += ", TCO " + FixedDouble(e.tco_usd(), 0) + " $";
    }
    out += line("cost", cost);
  }
  if (const std::string w = WearText(e); !w.empty()) out += line("battery", w);
  if (const std::string r = ReplacementText(e); !r.empty()) out += line("replacement", r);
  for (const v1::CycleResult& c : e.cycles()) {
    std::string text = OneLine(c.cycle()) + ": " + FixedDouble(c.fuel_g(), 1) + " g, " +
                       FixedDouble(c.l_per_100km(), 3) + " L/100 km over " + FixedDouble(c.distance_km(), 3) +
                       " km, " + std::to_string(c.shifts()) + " shifts";
    // The grid's SOC step (finer than the request's when the span refinement
    // re-solved the cycle; 0, left out, in rows stored before it).
    if (c.soc_step() > 0) text += ", SOC step " + ShortestDouble(c.soc_step());
    if (c.full_power_s() > 0) {
      text += "; trace shortfall " + FixedDouble(c.distance_shortfall_percent(), 3) + " %, max deficit " +
              FixedDouble(c.max_speed_deficit_kmh(), 2) + " km/h, " + FixedDouble(c.full_power_s(), 0) +
              " s at full power";
    }
    if (c.has_wear()) {
      text += "; wear " + Sig4(100 * c.battery_damage_per_100km()) + " %/100 km, peak " +
              FixedDouble(c.peak_c_rate(), 2) + " C, RMS " + FixedDouble(c.rms_c_rate(), 2) + " C, " +
              Sig4(c.equivalent_full_cycles()) + " full cycles";
    }
    out += line("cycle", text);
  }
  if (e.constraints_size() > 0) {
    out += "constraints  (value / bound)\n";
    for (const v1::ConstraintValue& c : e.constraints()) {
      const std::string name = Untrusted(c.name()) + " [" + (c.unit().empty() ? "-" : Untrusted(c.unit())) + "]";
      out += "  " + PadRight(name, 26) + PadRight(ConstraintNumber(c.value()) + " / " + Sig4(c.bound()), 22) +
             (c.ok() ? "ok" : "VIOLATED") + "\n";
    }
  }
  out += line("cache hit", e.cache_hit() ? "yes" : "no");
  out += line("compute", FixedDouble(e.compute_s(), 3) + " s");
  if (!e.key().empty()) out += line("key", e.key());
  return out;
}

std::string ServerInfoText(const v1::ServerInfo& i) {
  auto line = [](const std::string& label, const std::string& value) { return PadRight(label, 22) + value + "\n"; };
  std::string out;
  out += line("version", i.version());
  out += line("model", i.model_profile() + " v" + i.model_version());
  out += line("fingerprint", i.model_fingerprint());
  out += line("build", i.build_type() + ", " + i.compiler());
  out += line("grpc / protobuf", i.grpc_version() + " / " + i.protobuf_version());
  out += line("workers", std::to_string(i.workers()));
  out += line("concurrent studies", std::to_string(i.concurrent_studies()));
  out += line("queue size", std::to_string(i.queue_size()));
  out += line("cycles per request", std::to_string(i.max_cycles_per_request()));
  out += line("designs per lookup", std::to_string(i.max_designs_per_lookup()));
  out += line("page size", std::to_string(i.max_page_size()));
  out += line("cycle CSV bytes", std::to_string(i.max_cycle_csv_bytes()));
  out += line("message bytes", std::to_string(i.max_message_bytes()));
  return out;
}

std::string CyclesTable(const v1::ListCyclesResponse& r) {
  size_t name_width = 4;
  for (const v1::Cycle& c : r.cycles()) name_width = std::max(name_width, Untrusted(c.name()).size());
  std::string out = PadRight("NAME", name_width) + "  " + PadRight("SOURCE", 9) + PadLeft("SAMPLES", 8) +
                    PadLeft("DURATION", 10) + PadLeft("DIST km", 9) + PadLeft("MAX km/h", 10) +
                    PadLeft("MEAN km/h", 11) + "\n";
  for (const v1::Cycle& c : r.cycles()) {
    out += PadRight(Untrusted(c.name()), name_width) + "  " + PadRight(Untrusted(c.source()), 9) + PadLeft(std::to_string(c.samples()), 8) +
           PadLeft(FormatDuration(c.duration_s()), 10) + PadLeft(FixedDouble(c.distance_km(), 3), 9) +
           PadLeft(FixedDouble(c.max_speed_kmh(), 1), 10) + PadLeft(FixedDouble(c.mean_speed_kmh(), 2), 11) + "\n";
  }
  return out;
}

std::string StudiesTable(const std::vector<v1::Study>& studies) {
  size_t id_width = 2;
  for (const v1::Study& s : studies) id_width = std::max(id_width, Untrusted(s.id()).size());
  std::string out = PadRight("ID", id_width) + "  " + PadRight("STATE", 10) + PadRight("PHASE", 12) +
                    PadLeft("DONE/PLANNED", 12) + PadLeft("BEST (OBJECTIVE)", 24) + "  " + PadRight("CREATED", 18) +
                    "NAME\n";
  for (const v1::Study& s : studies) {
    const v1::StudyProgress& p = s.progress();
    const std::string phase = s.state() == v1::STUDY_STATE_QUEUED ? "-" : PhaseName(p.phase());
    out += PadRight(Untrusted(s.id()), id_width) + "  " + PadRight(StateName(s.state()), 10) + PadRight(phase, 12) +
           PadLeft(std::to_string(p.done()) + "/" + std::to_string(p.planned()), 12) +
           PadLeft(p.has_best() ? BestObjectiveText(p) : "--", 24) + "  " +
           PadRight(FormatUnixTime(s.created_unix_s()), 18) + Untrusted(s.spec().name()) + "\n";
  }
  return out;
}

std::string LookupText(const std::vector<v1::DesignVariables>& designs, const v1::LookupDesignsResponse& r) {
  std::string out;
  int found = 0;
  for (int i = 0; i < r.found_size(); ++i) {
    const v1::DesignEvaluation& e = r.evaluations(i);
    std::string line = PadLeft(std::to_string(i + 1), 4) + "  " + CompactDesign(designs[static_cast<size_t>(i)]);
    // Mass and retail price (the server sets them for every design), and the
    // TCO of a design with a fuel figure.
    std::string mass_cost;
    if (e.vehicle_mass_kg() > 0) mass_cost += "  " + FixedDouble(e.vehicle_mass_kg(), 0) + " kg";
    if (e.has_cost()) mass_cost += "  retail " + FixedDouble(e.cost().retail_usd(), 0) + " $";
    if (e.tco_usd() > 0) mass_cost += "  TCO " + FixedDouble(e.tco_usd(), 0) + " $";
    if (!r.found(i)) {
      line += "  not found" + mass_cost;
    } else {
      ++found;
      line += "  found  " + EvaluationStatusName(e.status());
      if (e.status() == v1::EVALUATION_STATUS_OPTIMAL) {
        line += "  " + FixedDouble(e.l_per_100km(), 3) + " L/100 km  " + FixedDouble(e.fuel_g(), 1) + " g";
      } else if (!e.message().empty()) {
        line += "  " + OneLine(e.message());
      }
      line += mass_cost;
      if (!e.key().empty()) line += "  key " + e.key();
    }
    out += line + "\n";
  }
  out += "found " + std::to_string(found) + " of " + std::to_string(r.found_size()) + "\n";
  return out;
}

}  // namespace hevsize::client
