// Copyright 2026 The hevsize Authors.
//
// The battery wear's conversion (model spec section 13: engine::DpOutcome's
// wear figures <-> hevsize.v1.OutcomeWear, engine::PackReplacement <->
// hevsize.v1.PackReplacement); declared in api/convert.h with the rest of
// the seam.
#include "api/convert.h"

namespace hevsize::api {

hevsize::v1::PackReplacement PackReplacementToProto(const engine::PackReplacement& r) {
  hevsize::v1::PackReplacement p;
  p.set_pack_price_usd(r.pack_price_usd);
  p.set_life_km(r.life_km);
  p.set_life_years(r.life_years);
  p.mutable_times_years()->Add(r.times_years.begin(), r.times_years.end());
  p.set_replacements(r.replacements);
  p.set_replacement_cost_usd(r.replacement_cost_usd);
  p.set_used_fraction_at_end(r.used_fraction_at_end);
  p.set_credit_usd(r.credit_usd);
  p.set_net_usd(r.net_usd);
  return p;
}

engine::PackReplacement PackReplacementFromProto(const hevsize::v1::PackReplacement& p) {
  engine::PackReplacement r;
  r.pack_price_usd = p.pack_price_usd();
  r.life_km = p.life_km();
  r.life_years = p.life_years();
  r.times_years.assign(p.times_years().begin(), p.times_years().end());
  r.replacements = p.replacements();
  r.replacement_cost_usd = p.replacement_cost_usd();
  r.used_fraction_at_end = p.used_fraction_at_end();
  r.credit_usd = p.credit_usd();
  r.net_usd = p.net_usd();
  return r;
}

void OutcomeWearToProto(const engine::DpOutcome& o, hevsize::v1::OutcomeWear* p) {
  p->set_battery_damage_per_100km(o.battery_damage_per_100km);
  p->set_battery_life_km(o.battery_life_km);
  p->set_peak_c_rate(o.peak_c_rate);
  p->set_rms_c_rate(o.rms_c_rate);
  p->set_wear_cost_g(o.wear_cost_g);
}

double PackLifeFullCycles(const hevsize::v1::DesignEvaluation& e) {
  double cycles = 0;
  double damage = 0;
  for (const hevsize::v1::CycleResult& c : e.cycles()) {
    cycles += c.equivalent_full_cycles();
    damage += c.battery_damage();
  }
  return damage > 0 ? cycles / damage : 0.0;
}

void OutcomeWearFromProto(const hevsize::v1::OutcomeWear& p, engine::DpOutcome* o) {
  o->has_wear = true;
  o->battery_damage_per_100km = p.battery_damage_per_100km();
  o->battery_life_km = p.battery_life_km();
  o->peak_c_rate = p.peak_c_rate();
  o->rms_c_rate = p.rms_c_rate();
  o->wear_cost_g = p.wear_cost_g();
}

}  // namespace hevsize::api
