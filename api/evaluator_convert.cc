// Copyright 2026 The hevsize Authors.
#include "api/evaluator_convert.h"

#include <cmath>
#include <map>
#include <string_view>
#include <type_traits>

#include "api/convert.h"
#include "api/display.h"
#include "engine/common/format.h"
#include "engine/cycle/drive_cycle.h"

namespace hevsize::api {
namespace {

using hevsize::v1::ModelField;

// One field to the wire, by its C++ type.
template <class T>
ModelField FieldToProto(std::string_view name, const T& v) {
  ModelField f;
  f.set_name(std::string(name));
  if constexpr (std::is_same_v<T, double>) {
    f.set_number(v);
  } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, bool>) {
    f.set_integer(static_cast<std::int64_t>(v));
  } else if constexpr (std::is_same_v<T, std::string>) {
    f.set_text(v);
  } else if constexpr (std::is_same_v<T, engine::DpBoundaryMethod>) {
    f.set_text(engine::DpBoundaryMethodName(v));
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    for (double x : v) f.mutable_numbers()->add_values(x);
  } else {
    static_assert(std::is_same_v<T, engine::LinearTable>, "a model field type without a wire form");
    for (double x : v.x) f.mutable_table()->add_x(x);
    for (double y : v.y) f.mutable_table()->add_y(y);
  }
  return f;
}

// One field from the wire into `out`; INVALID_ARGUMENT "<where>: <name> is
// not a <kind>" when the value case does not fit the C++ type.
template <class T>
Status FieldFromProto(const std::string& where, const ModelField& f, T* out) {
  auto wrong = [&](const char* kind) {
    return InvalidArgumentError(where + ": " + DisplayString(f.name(), 64) + " is not " + kind);
  };
  if constexpr (std::is_same_v<T, double>) {
    if (f.value_case() != ModelField::kNumber) return wrong("a number");
    *out = f.number();
  } else if constexpr (std::is_same_v<T, int>) {
    if (f.value_case() != ModelField::kInteger) return wrong("an integer");
    if (f.integer() < INT32_MIN || f.integer() > INT32_MAX) return wrong("an int32");
    *out = static_cast<int>(f.integer());
  } else if constexpr (std::is_same_v<T, bool>) {
    if (f.value_case() != ModelField::kInteger || (f.integer() != 0 && f.integer() != 1)) return wrong("0 or 1");
    *out = f.integer() == 1;
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (f.value_case() != ModelField::kText) return wrong("a text");
    *out = f.text();
  } else if constexpr (std::is_same_v<T, engine::DpBoundaryMethod>) {
    if (f.value_case() != ModelField::kText) return wrong("a boundary method name");
    bool found = false;
    for (engine::DpBoundaryMethod m : {engine::DpBoundaryMethod::kLevelSet, engine::DpBoundaryMethod::kNaive}) {
      if (f.text() == engine::DpBoundaryMethodName(m)) {
        *out = m;
        found = true;
      }
    }
    if (!found) return wrong("a known boundary method (level-set, naive)");
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    if (f.value_case() != ModelField::kNumbers) return wrong("a list of numbers");
    out->assign(f.numbers().values().begin(), f.numbers().values().end());
  } else {
    static_assert(std::is_same_v<T, engine::LinearTable>, "a model field type without a wire form");
    if (f.value_case() != ModelField::kTable) return wrong("a table");
    out->x.assign(f.table().x().begin(), f.table().x().end());
    out->y.assign(f.table().y().begin(), f.table().y().end());
  }
  return OkStatus();
}

// Fills every field `target` visits from `fields` (each exactly once; no
// other names).
template <class Target>
Status FieldsFromProto(const std::string& where, const google::protobuf::RepeatedPtrField<ModelField>& fields,
                       Target* target) {
  std::map<std::string, const ModelField*> by_name;
  for (const ModelField& f : fields) {
    if (!by_name.emplace(f.name(), &f).second) {
      return InvalidArgumentError(where + ": " + DisplayString(f.name(), 64) + " is given twice");
    }
  }
  Status status;
  size_t used = 0;
  engine::VisitFields(*target, [&](std::string_view name, auto& field, const auto&) {
    if (!status.ok()) return;
    const auto it = by_name.find(std::string(name));
    if (it == by_name.end()) {
      status = InvalidArgumentError(where + ": " + std::string(name) + " is missing");
      return;
    }
    ++used;
    status = FieldFromProto(where, *it->second, &field);
  });
  HEVSIZE_RETURN_IF_ERROR(status);
  if (used != by_name.size()) {
    // Some name is not visited: name the first such one.
    std::map<std::string, bool> visited;
    engine::VisitFields(*target, [&](std::string_view name, auto&, const auto&) { visited[std::string(name)] = true; });
    for (const auto& [name, f] : by_name) {
      if (!visited.count(name)) {
        return InvalidArgumentError(where + ": '" + DisplayString(name, 64) + "' is not a field of this build");
      }
    }
  }
  return OkStatus();
}

}  // namespace

hevsize::v1::EvaluationModel EvaluationModelToProto(const engine::ModelParameters& params,
                                                    const std::vector<engine::WeightedCycle>& cycles,
                                                    const engine::DpOptions& dp, const std::string& fingerprint) {
  hevsize::v1::EvaluationModel p;
  engine::VisitFields(params, [&](std::string_view name, const auto& field, const engine::FieldCheck&) {
    *p.add_params() = FieldToProto(name, field);
  });
  engine::VisitFields(dp, [&](std::string_view name, const auto& field, const engine::DpOptionRange&) {
    *p.add_dp() = FieldToProto(name, field);
  });
  for (const engine::WeightedCycle& c : cycles) {
    hevsize::v1::CycleSamples* s = p.add_cycles();
    s->set_name(c.cycle.name);
    s->set_weight(c.weight);
    s->set_time_step_s(c.cycle.time_step_s);
    s->mutable_time_s()->Add(c.cycle.time_s.begin(), c.cycle.time_s.end());
    s->mutable_speed_mps()->Add(c.cycle.speed_mps.begin(), c.cycle.speed_mps.end());
    s->mutable_grade()->Add(c.cycle.grade.begin(), c.cycle.grade.end());
  }
  p.set_fingerprint(fingerprint);
  return p;
}

StatusOr<EvaluationInputs> EvaluationModelFromProto(const hevsize::v1::EvaluationModel& p) {
  EvaluationInputs in;
  // The profile decides which fields exist (paper-2012 has no mass model).
  std::string profile;
  for (const ModelField& f : p.params()) {
    if (f.name() == "profile") profile = f.text();
  }
  if (profile.empty()) return InvalidArgumentError("model.params: profile is missing");
  // By a bounded prefix: an unknown name is echoed by the engine's message.
  HEVSIZE_ASSIGN_OR_RETURN(in.params, engine::ModelForProfile(DisplayString(profile, 64)));
  HEVSIZE_RETURN_IF_ERROR(FieldsFromProto("model.params", p.params(), &in.params));
  if (in.params.profile != profile) return InvalidArgumentError("model.params: profile changed while decoding");
  if (Status s = engine::ValidateModelParameters(in.params); !s.ok()) {
    return InvalidArgumentError("model.params: " + s.message());
  }
  HEVSIZE_RETURN_IF_ERROR(FieldsFromProto("model.dp", p.dp(), &in.dp));
  if (Status s = engine::ValidateDpOptions(in.dp); !s.ok()) return InvalidArgumentError("model.dp: " + s.message());
  HEVSIZE_RETURN_IF_ERROR(engine::ValidateDpOptionsForModel(in.dp, in.params, "model.dp."));
  if (p.cycles().empty()) return InvalidArgumentError("model.cycles: at least one cycle is needed");
  for (int i = 0; i < p.cycles_size(); ++i) {
    const hevsize::v1::CycleSamples& s = p.cycles(i);
    const std::string where = "model.cycles[" + std::to_string(i) + "]";
    if (!std::isfinite(s.weight()) || s.weight() <= 0) {
      return InvalidArgumentError(where + ".weight = " + ShortestDouble(s.weight()) + " must be finite and > 0");
    }
    engine::WeightedCycle c;
    c.weight = s.weight();
    c.cycle.name = s.name();
    c.cycle.source = "remote";
    c.cycle.time_step_s = s.time_step_s();
    c.cycle.time_s.assign(s.time_s().begin(), s.time_s().end());
    c.cycle.speed_mps.assign(s.speed_mps().begin(), s.speed_mps().end());
    c.cycle.grade.assign(s.grade().begin(), s.grade().end());
    // Its messages name the cycle: by a bounded prefix of the caller's name.
    c.cycle.name = DisplayString(s.name(), 64);
    if (Status st = engine::ValidateCycle(c.cycle); !st.ok()) return InvalidArgumentError(where + ": " + st.message());
    c.cycle.name = s.name();
    in.cycles.push_back(std::move(c));
  }
  in.fingerprint = p.fingerprint();
  return in;
}

hevsize::v1::DpOutcomeMessage DpOutcomeToProto(const engine::DpOutcome& o) {
  hevsize::v1::DpOutcomeMessage p;
  switch (o.status) {
    case engine::DpOutcome::Status::kOptimal: p.set_status(hevsize::v1::DpOutcomeMessage::STATUS_OPTIMAL); break;
    case engine::DpOutcome::Status::kInfeasible: p.set_status(hevsize::v1::DpOutcomeMessage::STATUS_INFEASIBLE); break;
    case engine::DpOutcome::Status::kFailed: p.set_status(hevsize::v1::DpOutcomeMessage::STATUS_FAILED); break;
  }
  p.set_message(o.message);
  p.set_objective(o.objective);
  p.set_fuel_g(o.fuel_g);
  for (const engine::CycleFuel& c : o.cycles) *p.add_cycles() = CycleFuelToProto(c);
  p.set_compute_s(o.compute_s);
  p.set_grid_error_estimate_g(o.grid_error_estimate_g);
  p.set_objective_error_estimate(o.objective_error_estimate);
  if (o.has_wear) OutcomeWearToProto(o, p.mutable_wear());
  return p;
}

StatusOr<engine::DpOutcome> DpOutcomeFromProto(const hevsize::v1::DpOutcomeMessage& p) {
  engine::DpOutcome o;
  switch (p.status()) {
    case hevsize::v1::DpOutcomeMessage::STATUS_OPTIMAL: o.status = engine::DpOutcome::Status::kOptimal; break;
    case hevsize::v1::DpOutcomeMessage::STATUS_INFEASIBLE: o.status = engine::DpOutcome::Status::kInfeasible; break;
    case hevsize::v1::DpOutcomeMessage::STATUS_FAILED: o.status = engine::DpOutcome::Status::kFailed; break;
    default: return InvalidArgumentError("outcome.status is unspecified");
  }
  o.message = p.message();
  o.objective = p.objective();
  o.fuel_g = p.fuel_g();
  for (const hevsize::v1::CycleResult& c : p.cycles()) o.cycles.push_back(CycleFuelFromProto(c));
  o.compute_s = p.compute_s();
  o.grid_error_estimate_g = p.grid_error_estimate_g();
  o.objective_error_estimate = p.objective_error_estimate();
  if (p.has_wear()) OutcomeWearFromProto(p.wear(), &o);
  return o;
}

}  // namespace hevsize::api
