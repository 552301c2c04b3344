// Copyright 2026 The hevsize Authors.
//
// DpSolver (engine/dp/dp_solver.h): optimality against exhaustive enumeration
// and against forward-simulated policies, replay of the trajectory through the
// model equations (model spec sections 2-6), thread determinism, no
// allocation in the stage loop, grid convergence on C-WTVC, the level-set
// boundary against the naive one, monotonicity in the bounds, infeasibility
// and cancellation outcomes, and SolveDp's argument checks.
//
// Every candidate control below comes from the same StageControls tables that
// the solver builds, and every SOC step is the exact Battery::Step of the
// forward pass (no SOC grid), so a policy simulated here is one of the control
// sequences the DP chooses from.
#include "engine/dp/dp_solver.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <ios>
#include <limits>
#include <memory>
#include <new>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/cancellation.h"
#include "engine/cycle/builtin_cycle.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_options.h"
#include "engine/design/cost_model.h"
#include "engine/dp/stage_controls.h"
#include "engine/powertrain/battery_wear.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/driveline.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/powertrain.h"
#include "engine/powertrain/vehicle.h"
#include "tests/test_support.h"

// GCC flags free() in the replacement operator delete as mismatched with the
// replacement operator new once both are inlined; they do match (malloc/free).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

// ---------------------------------------------------------------------------
// Counting global allocator (for DpSolverAllocationTest). Every form of
// operator new counts once and forwards to malloc / aligned_alloc.
namespace {

using ::hevsize::testing::StatusIs;
std::atomic<long> g_allocations{0};

void* CountedAlloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void* CountedAlignedAlloc(std::size_t n, std::align_val_t al) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = std::max(static_cast<std::size_t>(al), sizeof(void*));
  const std::size_t size = (std::max<std::size_t>(n, 1) + a - 1) / a * a;
  return std::aligned_alloc(a, size);
}
}  // namespace

void* operator new(std::size_t n) {
  if (void* p = CountedAlloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = CountedAlloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return CountedAlloc(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return CountedAlloc(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  if (void* p = CountedAlignedAlloc(n, a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  if (void* p = CountedAlignedAlloc(n, a)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return CountedAlignedAlloc(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return CountedAlignedAlloc(n, a);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

namespace hevsize::engine {
namespace {

using ::testing::HasSubstr;

constexpr double kInf = std::numeric_limits<double>::infinity();
// The DP's SOC-window tolerance (kSocTolerance in dp_solver.cc); the
// enumeration and the policies use the same one.
constexpr double kWindowTol = 1e-12;

Powertrain Make(const DesignVariables& d, const ModelParameters& p = PaperModel()) {
  StatusOr<Powertrain> pt = Powertrain::Create(p, d);
  HEVSIZE_CHECK(pt.ok()) << pt.status().ToString();
  return *std::move(pt);
}

DriveCycle MakeCycle(std::vector<double> speed, std::vector<double> grade = {}, double ts = 1.0) {
  DriveCycle c;
  c.name = "test";
  c.source = "test";
  c.time_step_s = ts;
  for (size_t k = 0; k < speed.size(); ++k) c.time_s.push_back(ts * static_cast<double>(k));
  if (grade.empty()) grade.assign(speed.size(), 0.0);
  c.speed_mps = std::move(speed);
  c.grade = std::move(grade);
  const Status s = ValidateCycleSamples(c);  // a few metres are enough for the solver
  HEVSIZE_CHECK(s.ok()) << s.ToString();
  return c;
}

// Samples [0, last] of `c`, where `last` is the first sample at or after
// `min_last` at standstill (so the slice ends stopped).
DriveCycle SliceEndingStopped(const DriveCycle& c, int min_last) {
  int last = min_last;
  while (last < static_cast<int>(c.speed_mps.size()) - 1 && c.speed_mps[last] != 0.0) ++last;
  HEVSIZE_CHECK(c.speed_mps[last] == 0.0);
  DriveCycle s;
  s.name = c.name + "-slice";
  s.source = c.source;
  s.time_step_s = c.time_step_s;
  s.time_s.assign(c.time_s.begin(), c.time_s.begin() + last + 1);
  s.speed_mps.assign(c.speed_mps.begin(), c.speed_mps.begin() + last + 1);
  s.grade.assign(c.grade.begin(), c.grade.begin() + last + 1);
  HEVSIZE_CHECK(ValidateCycleSamples(s).ok());
  return s;
}

DpResult Solve(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& o = DpOptions{}) {
  DpSolver solver(o);
  return solver.Solve(pt, cycle);
}

bool Near(double a, double b, double rel = 1e-9) { return std::abs(a - b) <= rel * std::max(1.0, std::abs(b)); }

// |a - b| <= 1e-9 * max(1, |b|): relative, absolute near zero.
::testing::AssertionResult RelNear(const char* ea, const char* eb, const char*, double a, double b,
                                   const char* what) {
  if (Near(a, b)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << what << ": " << ea << " = " << a << " vs " << eb << " = " << b
                                       << " (diff " << a - b << ")";
}
#define EXPECT_REL(a, b, what) EXPECT_PRED_FORMAT3(RelNear, a, b, what)

// ----------------------------------------------------------------- policies

// The exact battery step of the DP's forward pass: eq. 2.6 at the actual SOC,
// current limits, and the SOC window [soc_min, soc_max] (+-kWindowTol).
struct Transition {
  bool feasible = false;
  double current_a = 0;
  double soc_next = 0;
};

Transition StepBattery(const Powertrain& pt, double soc, double power_w) {
  const BatteryStep s = pt.battery().Step(soc, power_w, pt.params().time_step_s);
  const BatteryParameters& b = pt.params().battery;
  Transition t;
  t.current_a = s.current_a;
  t.soc_next = s.soc_next;
  t.feasible = s.feasible && s.soc_next >= b.soc_min - kWindowTol && s.soc_next <= b.soc_max + kWindowTol;
  return t;
}

// One admissible move at one stage: shift to `gear` (0-based) and control `control`.
struct Move {
  int gear = 0;
  int control = 0;
  int shift = 0;
  double fuel_g = 0;
  double motor_torque_nm = 0;
  double input_torque_nm = 0;
  double soc_next = 0;
};

// viable[k][g]: gear g can be driven at stage k and some gear sequence
// (|shift| <= 1) continues from it to the end (ignores the battery).
std::vector<std::vector<char>> ViableGears(const StageControls& sc) {
  const int n = sc.num_stages(), ng = sc.num_gears();
  std::vector<std::vector<char>> viable(n, std::vector<char>(ng, 0));
  for (int k = n - 1; k >= 0; --k) {
    for (int g = 0; g < ng; ++g) {
      if (sc.gear(k, g).num_controls == 0) continue;
      bool next = k == n - 1;
      for (int h = std::max(0, g - 1); !next && h <= std::min(ng - 1, g + 1); ++h) next = viable[k + 1][h];
      viable[k][g] = next;
    }
  }
  return viable;
}

struct PolicyOutcome {
  bool feasible = false;  // followed the cycle and ended with SOC_N >= SOC_0
  int failed_stage = -1;
  double fuel_g = 0;
  int shifts = 0;
  double objective_g = 0;
  double final_soc = 0;
};

// Chooses one of `moves` (non-empty) at stage k and SOC `soc`.
using Chooser = std::function<int(int k, double soc, const std::vector<Move>& moves)>;

// Forward simulation from (SOC_0, gear 1) with the stage tables and the exact
// battery step; `only_viable` keeps to gears from which the cycle can go on.
PolicyOutcome Simulate(const Powertrain& pt, const StageControls& sc, double beta, const Chooser& choose,
                       bool only_viable = true) {
  const auto viable = ViableGears(sc);
  PolicyOutcome out;
  double soc = pt.params().battery.soc_initial;
  int gear = 0;
  std::vector<Move> moves;
  for (int k = 0; k < sc.num_stages(); ++k) {
    moves.clear();
    for (int s = -1; s <= 1; ++s) {
      const int h = gear + s;
      if (h < 0 || h >= sc.num_gears()) continue;
      if (only_viable && !viable[k][h]) continue;
      const StageGear& sg = sc.gear(k, h);
      for (int c = 0; c < sg.num_controls; ++c) {
        const Transition t = StepBattery(pt, soc, sc.battery_power_w(k, h)[c]);
        if (!t.feasible) continue;
        moves.push_back(
            {h, c, s, sc.fuel_g(k, h)[c], sc.motor_torque(k, h)[c], sg.input_torque_nm, t.soc_next});
      }
    }
    if (moves.empty()) {
      out.failed_stage = k;
      return out;
    }
    const int i = choose(k, soc, moves);
    if (i < 0) {
      out.failed_stage = k;
      return out;
    }
    const Move& m = moves[i];
    out.fuel_g += m.fuel_g;
    out.shifts += std::abs(m.shift);
    soc = m.soc_next;
    gear = m.gear;
  }
  out.final_soc = soc;
  out.objective_g = out.fuel_g + beta * out.shifts;
  out.feasible = soc >= pt.params().battery.soc_initial;
  return out;
}

// Replays a DP trajectory as a policy: at each stage the move with the
// trajectory's gear and motor torque (exactly).
PolicyOutcome ReplayThroughTables(const Powertrain& pt, const StageControls& sc, double beta,
                                  const DpTrajectory& tr) {
  return Simulate(
      pt, sc, beta,
      [&](int k, double, const std::vector<Move>& moves) {
        for (int i = 0; i < static_cast<int>(moves.size()); ++i) {
          if (moves[i].gear + 1 == tr.gear[k] && moves[i].motor_torque_nm == tr.motor_torque_nm[k]) return i;
        }
        return -1;
      },
      /*only_viable=*/false);
}

// ------------------------------------------------------------- enumeration

struct Enumeration {
  const Powertrain* pt = nullptr;
  const StageControls* sc = nullptr;
  double beta = 0;
  double best = kInf;
  long leaves = 0;
  long feasible = 0;

  // Every (shift, control) sequence from stage k, gear g (0-based), SOC soc.
  void Run(int k, int g, double soc, double cost) {
    if (k == sc->num_stages()) {
      ++leaves;
      if (soc >= pt->params().battery.soc_initial - kWindowTol) {
        ++feasible;
        best = std::min(best, cost);
      }
      return;
    }
    for (int s = -1; s <= 1; ++s) {
      const int h = g + s;
      if (h < 0 || h >= sc->num_gears()) continue;
      const StageGear& sg = sc->gear(k, h);
      for (int c = 0; c < sg.num_controls; ++c) {
        const Transition t = StepBattery(*pt, soc, sc->battery_power_w(k, h)[c]);
        if (!t.feasible) continue;
        Run(k + 1, h, t.soc_next, cost + sc->fuel_g(k, h)[c] + beta * std::abs(s));
      }
    }
  }
};

// A 3-gear driveline keeps the enumeration small: 3 shifts x (controls + 1).
ModelParameters ThreeGearModel() {
  ModelParameters p = PaperModel();
  p.driveline.gear_ratios = {5.93, 3.36, 1.76};
  return p;
}

// Uniform in [lo, hi) from the raw mt19937 output (standardized, unlike
// std::uniform_real_distribution), so the cycles are the same everywhere.
double Uniform(std::mt19937& rng, double lo, double hi) { return lo + (hi - lo) * (rng() / 4294967296.0); }

// A random small cycle: start at rest, steps in [-0.8, +1.0] m/s per second,
// speed in [0, 7] m/s, grade in [-4 %, +6 %], rounded to 1e-3. Speeds below
// 0.5 m/s become standstill (v_1 becomes 0.5): a crawl at a few mm/s moves
// SOC by ~1e-7 per stage, less than any SOC grid cell (see below).
DriveCycle RandomSmallCycle(std::mt19937& rng, int stages) {
  std::vector<double> v(stages + 1), grade(stages + 1);
  v[0] = 0;
  for (int k = 1; k <= stages; ++k) {
    v[k] = std::clamp(v[k - 1] + Uniform(rng, -0.8, 1.0), 0.0, 7.0);
    if (v[k] < 0.5) v[k] = k == 1 ? 0.5 : 0.0;
  }
  for (int k = 0; k <= stages; ++k) grade[k] = Uniform(rng, -0.04, 0.06);
  for (double& x : v) x = std::round(x * 1000) / 1000;
  for (double& x : grade) x = std::round(x * 1000) / 1000;
  return MakeCycle(v, grade);
}

std::string Describe(const DriveCycle& c) {
  std::string s = "v =";
  char buf[32];
  for (double x : c.speed_mps) {
    std::snprintf(buf, sizeof buf, " %.3f", x);
    s.append(buf);
  }
  s.append(", grade =");
  for (double x : c.grade) {
    std::snprintf(buf, sizeof buf, " %.3f", x);
    s.append(buf);
  }
  return s;
}

// Why the SOC grid is fine here. The enumeration steps the battery exactly;
// the DP interpolates J_k+1 and L_k+1 between SOC nodes. J is a staircase in
// SOC: it jumps wherever some cheaper continuation becomes feasible
// (SOC_N = SOC_0), and the optimum is by nature a continuation that only just
// is (its margin SOC_N - SOC_0 is ~1e-5 .. 5e-4 here). Interpolation is exact
// unless a jump lies inside the cell that the candidate falls in, so the cell
// must be small against those margins and the per-stage SOC moves (~1e-5 ..
// 1e-3 with these 30 Ah packs), not against the SOC window. Measured over 120
// cases (the first 30 cycles of this generator x 2 designs x 2 control
// grids): soc_step 1e-4: 25 cases off (gaps 0.3 % .. 18 %); 1e-5: 1 case off
// (6.7 %, optimum's margin 1.9e-6 < the cell); 5e-6: none; 2e-6: none. On
// the coarse grid soc_step 0.05 (second test below) 9 of the 16 cases here
// are off by 2.1 % .. 83 %; a 180 Ah pack (bat_ah 3, SOC moves ~1e-4 per
// stage) with soc_step 0.1 or 0.05 was off by 11 .. 32 %: a big pack makes
// the moves smaller against the cell, so it hurts instead of helping.
// 80001 nodes x 6 layers x 3 gears x 2 tables = 23 MB, ~0.1 s per solve.
constexpr double kFineSocStep = 5e-6;
// On every case at kFineSocStep the DP's trajectory is the enumeration's
// optimal sequence (gap 0 to the last digit printed).
constexpr double kEnumRelTol = 1e-6;

// Two designs with 30 Ah packs (SOC moves well above the fine grid's cell),
// driving the 3-gear model.
std::vector<DesignVariables> EnumerationDesigns() {
  DesignVariables a = BaselineDesign();
  a.bat_num = 0.5;  // 12.5 modules, 157 V; 10C = 300 A caps pure electric at ~45 kW
  a.bat_ah = 0.5;
  DesignVariables b;
  b.mot_tor = 1.5;
  b.motorp = 1.2;
  b.vdscale = 0.8;
  b.bat_num = 1.0;
  b.bat_ah = 0.5;
  b.i0 = 5.5;
  return {a, b};
}

struct EnumCase {
  DesignVariables design;
  DriveCycle cycle;
  int controls = 2;
};

std::vector<EnumCase> EnumerationCases() {
  std::mt19937 rng(20260613);
  std::vector<DriveCycle> cycles;
  for (int i = 0; i < 4; ++i) cycles.push_back(RandomSmallCycle(rng, 5));
  std::vector<EnumCase> cases;
  for (const DesignVariables& d : EnumerationDesigns()) {
    for (const DriveCycle& c : cycles) {
      for (int controls : {2, 3}) cases.push_back({d, c, controls});
    }
  }
  return cases;
}

struct EnumOutcome {
  DpResult dp;
  Enumeration e;
};

// Solves one case with the DP and by enumeration, and checks what holds at
// any grid: the DP's trajectory is one of the enumerated sequences (so its
// objective is >= the optimum) and replays to its objective.
void SolveCase(const EnumCase& ec, double soc_step, EnumOutcome* out) {
  const Powertrain pt = Make(ec.design, ThreeGearModel());
  DpOptions o;
  o.soc_step = soc_step;
  o.torque_controls = ec.controls;
  out->dp = Solve(pt, ec.cycle, o);
  StageControls sc;
  sc.Build(pt, ec.cycle, ec.controls);
  Enumeration& e = out->e;
  e = Enumeration{};
  e.pt = &pt;
  e.sc = &sc;
  e.beta = o.shift_penalty_g;
  e.Run(0, 0, pt.params().battery.soc_initial, 0.0);
  e.pt = nullptr;
  e.sc = nullptr;
  const DpResult& r = out->dp;
  std::printf("[enum] %s | %s | soc_step %g, %d controls: %ld sequences, %ld feasible, optimum %.9f g; DP %s %.9f g"
              " (%+.3g %%)\n",
              FormatDesign(ec.design).c_str(), Describe(ec.cycle).c_str(), soc_step, ec.controls, e.leaves,
              e.feasible, e.best, DpTerminationName(r.termination), r.objective_g,
              100 * (r.objective_g / e.best - 1));
  if (r.termination != DpTermination::kOptimal) return;
  const PolicyOutcome replay = ReplayThroughTables(pt, sc, o.shift_penalty_g, r.trajectory);
  ASSERT_EQ(replay.failed_stage, -1) << "the DP's trajectory is not a sequence of table controls";
  EXPECT_GE(replay.final_soc, pt.params().battery.soc_initial - kWindowTol);
  EXPECT_NEAR(replay.objective_g, r.objective_g, 1e-9 * std::max(1.0, r.objective_g));
  ASSERT_GT(e.feasible, 0) << "the DP found a sequence the enumeration rejects";
  // It cannot beat the optimum over the same control set.
  EXPECT_GE(r.objective_g, e.best - 1e-9);
}

TEST(DpSolverOptimalityTest, MatchesExhaustiveEnumerationOnSmallProblems) {
  int compared = 0;
  for (const EnumCase& ec : EnumerationCases()) {
    SCOPED_TRACE(FormatDesign(ec.design) + " | " + Describe(ec.cycle) + " | controls " + std::to_string(ec.controls));
    EnumOutcome out;
    SolveCase(ec, kFineSocStep, &out);
    if (out.e.feasible == 0) {
      EXPECT_EQ(out.dp.termination, DpTermination::kInfeasible);
      continue;
    }
    ASSERT_EQ(out.dp.termination, DpTermination::kOptimal) << out.dp.message;
    // ... and on this grid it finds it.
    EXPECT_LE(out.dp.objective_g, out.e.best * (1 + kEnumRelTol));
    ++compared;
  }
  EXPECT_GE(compared, 12);  // of 16; all were feasible when measured
}

// The same problems on a coarse SOC grid: only the bounds that hold on any
// grid (one-sided: the DP is never below the optimum, its trajectory replays).
TEST(DpSolverOptimalityTest, CoarseGridIsNeverBelowTheEnumeration) {
  for (const EnumCase& ec : EnumerationCases()) {
    SCOPED_TRACE(FormatDesign(ec.design) + " | " + Describe(ec.cycle) + " | controls " + std::to_string(ec.controls));
    EnumOutcome out;
    SolveCase(ec, 0.05, &out);
  }
}

// ----------------------------------------------------- policies vs the DP

// The DP's grid tolerance: a policy over the same tables may come this close
// to (but not below) the DP's objective because the DP's cost-to-go is
// interpolated on the SOC grid (the default grid is within 0.5 % of the
// converged fuel, model spec section 8).
constexpr double kPolicyGridTol = 0.005;

TEST(DpSolverOptimalityTest, NoPolicyBeatsTheDp) {
  const Powertrain pt = Make(BaselineDesign());
  const DriveCycle cycle = SliceEndingStopped(BuiltinUrbanDeliveryCycle(), 300);
  const DpOptions o;
  const DpResult r = Solve(pt, cycle, o);
  ASSERT_EQ(r.termination, DpTermination::kOptimal) << r.message;
  StageControls sc;
  sc.Build(pt, cycle, o.torque_controls);
  const double beta = o.shift_penalty_g;
  const double soc0 = pt.params().battery.soc_initial;
  const double floor = r.objective_g * (1 - kPolicyGridTol);
  std::printf("[policy] %d stages: DP objective %.6f g (fuel %.6f g, %d shifts, SOC_N %.6f)\n", cycle.num_stages(),
              r.objective_g, r.fuel_g, r.shifts, r.final_soc);

  // The DP's own trajectory replayed through the tables is a policy too.
  const PolicyOutcome replay = ReplayThroughTables(pt, sc, beta, r.trajectory);
  ASSERT_EQ(replay.failed_stage, -1);
  EXPECT_NEAR(replay.objective_g, r.objective_g, 1e-9 * r.objective_g);

  int feasible = 0;
  auto check = [&](const std::string& name, const PolicyOutcome& p) {
    std::printf("[policy] %-28s %s objective %.6f g (fuel %.6f, shifts %d, SOC_N %.6f)\n", name.c_str(),
                p.feasible ? "feasible  " : (p.failed_stage >= 0 ? "dead end  " : "SOC_N low "), p.objective_g,
                p.fuel_g, p.shifts, p.final_soc);
    if (!p.feasible) return;
    ++feasible;
    EXPECT_GE(p.objective_g, floor) << name << " beats the DP (" << r.objective_g << " g)";
  };

  // (a) Rule-based: per gear, regenerate as much as possible when braking;
  // when driving, engine only (T_m = 0), or the least assist when the engine
  // alone cannot, pure electric when SOC > SOC_0 + 0.02, and the most charging
  // when SOC < SOC_0. Gear: the least stage fuel + beta*|shift| (ties: higher SOC).
  auto rule = [&](int, double soc, const std::vector<Move>& moves) {
    int best = -1;
    double best_cost = kInf, best_soc = -kInf;
    for (int h = 0; h < sc.num_gears(); ++h) {
      int pick = -1;
      for (int i = 0; i < static_cast<int>(moves.size()); ++i) {
        const Move& m = moves[i];
        if (m.gear != h) continue;
        if (pick < 0) {
          pick = i;
          continue;
        }
        const Move& p = moves[pick];
        bool better;
        if (m.input_torque_nm <= 0) {
          better = m.soc_next > p.soc_next;  // most regeneration
        } else if (soc > soc0 + 0.02) {
          better = m.fuel_g < p.fuel_g;  // pure electric if possible
        } else if (soc < soc0) {
          better = m.soc_next > p.soc_next;  // charge
        } else {
          // engine only, else the smallest assist
          better = std::abs(m.motor_torque_nm) < std::abs(p.motor_torque_nm);
        }
        if (better) pick = i;
      }
      if (pick < 0) continue;
      const Move& p = moves[pick];
      const double cost = p.fuel_g + beta * std::abs(p.shift);
      if (cost < best_cost - 1e-12 || (std::abs(cost - best_cost) <= 1e-12 && p.soc_next > best_soc)) {
        best = pick;
        best_cost = cost;
        best_soc = p.soc_next;
      }
    }
    return best;
  };
  check("rule-based", Simulate(pt, sc, beta, rule));

  // (a') ECMS-like policies: minimize fuel + beta*|shift| + lambda*(SOC_k - SOC_k+1)
  // with a SOC feedback on lambda [g per unit SOC], several lambdas.
  for (double lambda : {2000.0, 3000.0, 4000.0, 5000.0, 6500.0, 8000.0}) {
    auto ecms = [&](int, double soc, const std::vector<Move>& moves) {
      const double l = lambda * (1 + 20 * (soc0 - soc));
      int best = -1;
      double best_cost = kInf;
      for (int i = 0; i < static_cast<int>(moves.size()); ++i) {
        const Move& m = moves[i];
        const double cost = m.fuel_g + beta * std::abs(m.shift) + l * (soc - m.soc_next);
        if (cost < best_cost) {
          best_cost = cost;
          best = i;
        }
      }
      return best;
    };
    check("ecms lambda=" + std::to_string(static_cast<int>(lambda)), Simulate(pt, sc, beta, ecms));
  }

  // (b) 20 random policies (seeded): a uniform pick among the admissible moves,
  // restricted to the non-discharging ones while SOC < SOC_0 + 0.01.
  std::mt19937 rng(4242);
  for (int i = 0; i < 20; ++i) {
    auto random = [&](int, double soc, const std::vector<Move>& moves) {
      std::vector<int> pool;
      if (soc < soc0 + 0.01) {
        for (int j = 0; j < static_cast<int>(moves.size()); ++j) {
          if (moves[j].soc_next >= soc) pool.push_back(j);
        }
      }
      if (pool.empty()) {
        for (int j = 0; j < static_cast<int>(moves.size()); ++j) pool.push_back(j);
      }
      std::uniform_int_distribution<int> pick(0, static_cast<int>(pool.size()) - 1);
      return pool[pick(rng)];
    };
    check("random #" + std::to_string(i), Simulate(pt, sc, beta, random));
  }
  std::printf("[policy] %d feasible policies checked\n", feasible);
  EXPECT_GE(feasible, 10);
}

// ----------------------------------------------------------------- replay

// Replays `r` through the model equations of sections 2-6 and checks every
// per-stage quantity to 1e-9 relative (absolute near zero).
void ExpectReplays(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& o, const DpResult& r) {
  ASSERT_EQ(r.termination, DpTermination::kOptimal) << r.message;
  const DpTrajectory& tr = r.trajectory;
  const int n = cycle.num_stages();
  ASSERT_EQ(tr.size(), n);
  for (const size_t size : {tr.speed_mps.size(), tr.gear.size(), tr.shift.size(), tr.input_speed_rad_s.size(),
                            tr.input_torque_nm.size(), tr.engine_speed_rad_s.size(), tr.engine_torque_nm.size(),
                            tr.motor_torque_nm.size(), tr.brake_torque_nm.size(), tr.battery_power_w.size(),
                            tr.battery_current_a.size(), tr.fuel_rate_g_s.size()}) {
    ASSERT_EQ(size, static_cast<size_t>(n));
  }
  ASSERT_EQ(tr.soc.size(), static_cast<size_t>(n + 1));
  const ModelParameters& p = pt.params();
  const double ts = p.time_step_s;
  const double idle = pt.engine().idle_speed_rad_s();
  EXPECT_EQ(tr.soc[0], p.battery.soc_initial);
  double fuel = 0;
  int shifts = 0;
  int gear = 1;  // gear_0 = 1
  for (int k = 0; k < n; ++k) {
    SCOPED_TRACE("stage " + std::to_string(k));
    EXPECT_EQ(tr.time_s[k], cycle.time_s[k]);
    // Eq. 2.8 from gear 1.
    ASSERT_LE(std::abs(tr.shift[k]), 1);
    const int next = NextGear(gear, tr.shift[k], pt.num_gears());
    ASSERT_EQ(tr.gear[k], next);
    ASSERT_EQ(tr.gear[k], gear + tr.shift[k]);  // no clamping needed: DP never shifts past 1 or 9
    shifts += std::abs(tr.shift[k]);
    gear = tr.gear[k];
    // Eq. 2.9 with the stage's mean speed, acceleration and grade.
    const double v = 0.5 * (cycle.speed_mps[k] + cycle.speed_mps[k + 1]);
    const double a = (cycle.speed_mps[k + 1] - cycle.speed_mps[k]) / ts;
    EXPECT_REL(tr.speed_mps[k], v, "mean speed");
    const WheelDemand d = ComputeWheelDemand(p.vehicle, v, a, cycle.grade[k]);
    const double tm = tr.motor_torque_nm[k];
    double t_in = 0, w = 0, te = 0, we = 0, fuel_rate = 0, brake = 0, power = 0;
    if (v > 0) {
      // Eq. 2.7.
      const double ratio = pt.Ratio(gear);
      w = ratio * d.speed_rad_s;
      t_in = InputTorqueForWheelTorque(p.driveline, d.torque_nm, w, ratio);
      EXPECT_FALSE(pt.motor().OverSpeed(w));
      EXPECT_LE(std::abs(tm), pt.motor().MaxTorque(w) * (1 + 1e-12));
      if (t_in > 0) {
        te = t_in - tm;
        EXPECT_GE(te, -1e-9);
        EXPECT_LE(tm, t_in + 1e-9);
        te = std::max(te, 0.0);
        if (te > 0) {
          we = std::max(w, idle);
          EXPECT_LE(w, pt.engine().max_speed_rad_s()) << "engine torque above its max speed";
          EXPECT_LE(te, pt.engine().MaxTorque(we) * (1 + 1e-12));
          fuel_rate = pt.engine().FuelRate(te, we) * 1000.0;  // g/s
        }
      } else {
        EXPECT_LE(tm, 1e-12);
        EXPECT_GE(tm, t_in - 1e-9);
        brake = t_in - tm;
      }
      power = pt.motor().ElectricalPower(tm, w);
    } else {
      EXPECT_EQ(tm, 0.0);
    }
    EXPECT_REL(tr.input_speed_rad_s[k], w, "input speed");
    EXPECT_REL(tr.input_torque_nm[k], t_in, "input torque");
    EXPECT_REL(tr.engine_torque_nm[k], te, "engine torque");
    EXPECT_REL(tr.engine_speed_rad_s[k], we, "engine speed");
    EXPECT_REL(tr.fuel_rate_g_s[k], fuel_rate, "fuel rate");
    EXPECT_REL(tr.brake_torque_nm[k], brake, "brake torque");
    EXPECT_LE(tr.brake_torque_nm[k], 0.0);
    EXPECT_REL(tr.battery_power_w[k], power, "battery power");
    // Torque balance T_in = T_e + T_m + T_brake.
    EXPECT_REL(tr.engine_torque_nm[k] + tr.motor_torque_nm[k] + tr.brake_torque_nm[k], t_in, "torque balance");
    // Eq. 2.6 at the actual SOC.
    const BatteryStep step = pt.battery().Step(tr.soc[k], power, ts);
    EXPECT_TRUE(step.feasible);
    EXPECT_REL(tr.battery_current_a[k], step.current_a, "current");
    EXPECT_REL(tr.soc[k + 1], step.soc_next, "SOC_k+1");
    EXPECT_GE(tr.soc[k + 1], p.battery.soc_min - 1e-9);
    EXPECT_LE(tr.soc[k + 1], p.battery.soc_max + 1e-9);
    fuel += fuel_rate * ts;
  }
  EXPECT_REL(r.fuel_g, fuel, "total fuel");
  EXPECT_EQ(r.shifts, shifts);
  EXPECT_EQ(r.final_soc, tr.soc[n]);
  EXPECT_GE(r.final_soc, p.battery.soc_initial - 1e-9);
  EXPECT_REL(r.objective_g, r.fuel_g + o.shift_penalty_g * r.shifts, "objective");
  // Distance (trapezoidal) and the derived figures.
  const double km = ComputeCycleStats(cycle).distance_m / 1000.0;
  EXPECT_REL(r.distance_km, km, "distance");
  const double litres = r.fuel_g / 1000.0 / p.engine.fuel_density_kg_l;
  EXPECT_REL(r.l_per_100km, litres / km * 100.0, "L/100 km");
  EXPECT_REL(r.mpg, (km / 1.609344) / (litres / 3.785411784), "mpg");
  EXPECT_EQ(r.stages, n);
  EXPECT_EQ(r.gears, pt.num_gears());
}

TEST(DpSolverReplayTest, BuiltinCycleBaselineReplaysThroughTheModel) {
  const Powertrain pt = Make(BaselineDesign());
  const DriveCycle cycle = BuiltinUrbanDeliveryCycle();
  const DpOptions o;
  const DpResult r = Solve(pt, cycle, o);
  std::printf("[replay] builtin baseline: fuel %.6f g, %d shifts, objective %.6f g, SOC_N %.9f, %.2f L/100km\n",
              r.fuel_g, r.shifts, r.objective_g, r.final_soc, r.l_per_100km);
  ExpectReplays(pt, cycle, o, r);
  EXPECT_EQ(r.soc_nodes, 161);
  EXPECT_NEAR(r.soc_step, 0.0025, 1e-15);
  EXPECT_EQ(r.torque_controls, 11);
  EXPECT_GT(r.evaluations, 0);
  EXPECT_GT(r.memory_bytes, 0u);
  EXPECT_EQ(r.message, "optimal on the grid");
}

TEST(DpSolverReplayTest, GradedSliceOtherDesignAndGridReplays) {
  // The first ~300 s of the built-in cycle with a +-4 % grade wave (period 120 s).
  DriveCycle cycle = SliceEndingStopped(BuiltinUrbanDeliveryCycle(), 300);
  for (size_t k = 0; k < cycle.grade.size(); ++k) cycle.grade[k] = 0.04 * std::sin(2 * kPi * k / 120.0);
  ASSERT_TRUE(ValidateCycle(cycle).ok());
  const Powertrain pt = Make(PaperOptimumDesign());
  DpOptions o;
  o.soc_step = 0.005;
  o.torque_controls = 7;
  o.shift_penalty_g = 1.5;
  const DpResult r = Solve(pt, cycle, o);
  std::printf("[replay] graded slice, paper optimum: fuel %.6f g, %d shifts, SOC_N %.9f\n", r.fuel_g, r.shifts,
              r.final_soc);
  ExpectReplays(pt, cycle, o, r);
  // Braking downhill uses the friction brake somewhere.
  double min_brake = 0;
  for (double b : r.trajectory.brake_torque_nm) min_brake = std::min(min_brake, b);
  EXPECT_LT(min_brake, 0.0);
}

// ------------------------------------------------------- thread determinism

TEST(DpSolverThreadsTest, ResultIsBitIdenticalForAnyThreadCount) {
  const Powertrain pt = Make(BaselineDesign());
  const DriveCycle cycle = BuiltinUrbanDeliveryCycle();
  DpOptions o;
  o.threads = 1;
  const DpResult r1 = Solve(pt, cycle, o);
  ASSERT_EQ(r1.termination, DpTermination::kOptimal);
  for (int threads : {2, 3}) {
    SCOPED_TRACE(threads);
    o.threads = threads;
    const DpResult r = Solve(pt, cycle, o);
    ASSERT_EQ(r.termination, DpTermination::kOptimal);
    EXPECT_EQ(r.threads, threads);
    EXPECT_EQ(r.fuel_g, r1.fuel_g);
    EXPECT_EQ(r.objective_g, r1.objective_g);
    EXPECT_EQ(r.final_soc, r1.final_soc);
    EXPECT_EQ(r.shifts, r1.shifts);
    EXPECT_EQ(r.evaluations, r1.evaluations);
    const DpTrajectory &a = r.trajectory, &b = r1.trajectory;
    EXPECT_EQ(a.gear, b.gear);
    EXPECT_EQ(a.shift, b.shift);
    EXPECT_EQ(a.soc, b.soc);
    EXPECT_EQ(a.input_speed_rad_s, b.input_speed_rad_s);
    EXPECT_EQ(a.input_torque_nm, b.input_torque_nm);
    EXPECT_EQ(a.engine_speed_rad_s, b.engine_speed_rad_s);
    EXPECT_EQ(a.engine_torque_nm, b.engine_torque_nm);
    EXPECT_EQ(a.motor_torque_nm, b.motor_torque_nm);
    EXPECT_EQ(a.brake_torque_nm, b.brake_torque_nm);
    EXPECT_EQ(a.battery_power_w, b.battery_power_w);
    EXPECT_EQ(a.battery_current_a, b.battery_current_a);
    EXPECT_EQ(a.fuel_rate_g_s, b.fuel_rate_g_s);
  }
}

// --------------------------------------------------------------- allocation

TEST(DpSolverAllocationTest, StageLoopAllocatesNothing) {
  const Powertrain pt = Make(BaselineDesign());
  const DriveCycle full = BuiltinUrbanDeliveryCycle();
  const DriveCycle half = SliceEndingStopped(full, full.num_stages() / 2);
  ASSERT_GT(half.num_stages(), full.num_stages() * 2 / 5);
  ASSERT_LT(half.num_stages(), full.num_stages() * 3 / 5);
  const DpOptions o;  // threads = 1: no thread objects
  DpSolver solver(o);
  solver.Reserve(full.num_stages(), pt.num_gears());

  long before = g_allocations.load();
  const DpResult cold = solver.Solve(pt, full);
  const long cold_count = g_allocations.load() - before;
  ASSERT_EQ(cold.termination, DpTermination::kOptimal);

  before = g_allocations.load();
  const DpResult warm = solver.Solve(pt, full);
  const long warm_count = g_allocations.load() - before;
  ASSERT_EQ(warm.termination, DpTermination::kOptimal);

  before = g_allocations.load();
  const DpResult short_run = solver.Solve(pt, half);
  const long half_count = g_allocations.load() - before;
  ASSERT_EQ(short_run.termination, DpTermination::kOptimal);

  std::printf("[alloc] solve of %d stages: first %ld allocations, second %ld; solve of %d stages: %ld\n",
              full.num_stages(), cold_count, warm_count, half.num_stages(), half_count);
  // Nothing scales with the number of stages ...
  EXPECT_EQ(warm_count, half_count);
  // ... and what is left is the result (trajectory vectors, message).
  EXPECT_LT(warm_count, 200);
  EXPECT_LT(cold_count, 400);
  // The warm solve reproduces the cold one.
  EXPECT_EQ(warm.objective_g, cold.objective_g);
  EXPECT_EQ(warm.trajectory.soc, cold.trajectory.soc);
}

// -------------------------------------------------------------- convergence

// Measured on C-WTVC (soc_step 0.0025 / 0.00125 / 0.000625, 11 controls):
//   baseline       3242.0441  3239.6824  3238.9140 g   default vs /4: +0.097 %, /2 vs /4: +0.024 %
//   paper optimum  3237.5781  3237.0458  3235.6982 g   default vs /4: +0.058 %, /2 vs /4: +0.042 %
TEST(DpSolverConvergenceTest, DefaultGridIsWithinHalfAPercentOnCwtvc) {
  HEVSIZE_REQUIRE_SHARED_FILE(path, "cycles/cwtvc.csv");
  const StatusOr<DriveCycle> cycle = ReadCycleCsv(path);
  ASSERT_TRUE(cycle.ok()) << cycle.status().ToString();
  for (const DesignVariables& d : {BaselineDesign(), PaperOptimumDesign()}) {
    SCOPED_TRACE(FormatDesign(d));
    const Powertrain pt = Make(d);
    double fuel[3];
    const double base_step = DpOptions{}.soc_step;
    for (int i = 0; i < 3; ++i) {
      DpOptions o;
      o.soc_step = base_step / (1 << i);
      o.threads = 2;
      const DpResult r = Solve(pt, *cycle, o);
      ASSERT_EQ(r.termination, DpTermination::kOptimal) << r.message;
      fuel[i] = r.fuel_g;
    }
    const double d_default = (fuel[0] - fuel[2]) / fuel[2], d_half = (fuel[1] - fuel[2]) / fuel[2];
    std::printf("[convergence] %s: fuel %.4f / %.4f / %.4f g; default vs /4 %+.4f %%, /2 vs /4 %+.4f %%\n",
                FormatDesign(d).c_str(), fuel[0], fuel[1], fuel[2], 100 * d_default, 100 * d_half);
    EXPECT_LT(std::abs(d_default), 0.005);
    EXPECT_LT(std::abs(d_half), 0.003);
  }
}

// ------------------------------------------------------- level set vs naive

void ExpectLevelSetBeatsNaive(const Powertrain& pt, const DriveCycle& cycle, const char* label) {
  DpOptions o;
  o.threads = 2;
  const DpResult level = Solve(pt, cycle, o);
  o.boundary = DpBoundaryMethod::kNaive;
  const DpResult naive = Solve(pt, cycle, o);
  std::printf("[boundary] %s: level-set %s %.4f g; naive %s %.4f g (%s)\n", label,
              DpTerminationName(level.termination), level.objective_g, DpTerminationName(naive.termination),
              naive.objective_g, naive.message.c_str());
  ASSERT_EQ(level.termination, DpTermination::kOptimal) << level.message;
  if (naive.termination == DpTermination::kOptimal) {
    EXPECT_GT(naive.objective_g, level.objective_g);
  } else {
    EXPECT_EQ(naive.termination, DpTermination::kInfeasible);
    EXPECT_FALSE(naive.message.empty());
  }
}

TEST(DpSolverBoundaryTest, LevelSetBeatsNaiveOnCwtvc) {
  HEVSIZE_REQUIRE_SHARED_FILE(path, "cycles/cwtvc.csv");
  const StatusOr<DriveCycle> cycle = ReadCycleCsv(path);
  ASSERT_TRUE(cycle.ok()) << cycle.status().ToString();
  ExpectLevelSetBeatsNaive(Make(BaselineDesign()), *cycle, "C-WTVC baseline");
}

TEST(DpSolverBoundaryTest, LevelSetBeatsNaiveOnBuiltinCycle) {
  ExpectLevelSetBeatsNaive(Make(BaselineDesign()), BuiltinUrbanDeliveryCycle(), "builtin baseline");
}

// Regression: a start exactly on a feasible node next to an unreachable one.
// With every stage at standstill, SOC never moves, the fuel is 0 and
// SOC_N = SOC_0 = 0.6. In floating point (0.6 - 0.4)/0.0025 is
// 79.99999999999999, so the start interpolates between node 80 (SOC 0.6,
// feasible) and node 79 (0.5975, unreachable under the naive terminal cost)
// with a weight of ~1.4e-14 on the latter. With an infinite unreachable cost
// (the solver as first read for these tests) that gave inf, and the naive
// method reported INFEASIBLE; with the finite 1e30 it is 1.4e16 < 1e20, feasible.
TEST(DpSolverBoundaryTest, NaiveAcceptsAStartOnAFeasibleNode) {
  const Powertrain pt = Make(BaselineDesign());
  const DriveCycle cycle = MakeCycle(std::vector<double>(11, 0.0));
  DpOptions o;
  o.boundary = DpBoundaryMethod::kLevelSet;
  const DpResult level = Solve(pt, cycle, o);
  ASSERT_EQ(level.termination, DpTermination::kOptimal) << level.message;
  EXPECT_EQ(level.fuel_g, 0.0);
  EXPECT_EQ(level.final_soc, 0.6);
  o.boundary = DpBoundaryMethod::kNaive;
  const DpResult naive = Solve(pt, cycle, o);
  EXPECT_EQ(naive.termination, DpTermination::kOptimal) << naive.message;
  EXPECT_EQ(naive.fuel_g, 0.0);
}

// ------------------------------------------------------------- monotonicity

// A looser bound never raises the optimum, up to the grid's interpolation
// noise: a looser problem's DP is not a superset search on the same grid
// (another window moves the nodes; another motor changes the control grid),
// so strict monotonicity can fail by the DP's grid error. The tolerance is
// 0.1 % of the baseline's objective (the default grid is within 0.1 % of the
// converged fuel on C-WTVC, see the convergence test). Measured (objective_g):
//   builtin, baseline                  2179.7955 g
//   builtin, mot_tor = motorp = 1.3    2132.2429 g  (-2.18 %)
//   builtin, SOC window [0.35, 0.85]   2179.7955 g  (the window never binds)
//   descent + long flat, baseline       876.2152 g  (SOC reaches 0.8000)
//   descent + long flat, wide window    736.8365 g  (-15.9 %, SOC to 0.837)
//   long flat + descent, baseline       733.7210 g  (SOC down to 0.4001)
//   long flat + descent, wide window    553.2269 g  (-24.6 %, SOC to 0.3500)
constexpr double kMonotoneTol = 0.001;

// 0 -> 12 m/s at 0.5 m/s^2, then phases (duration [s], grade) at 12 m/s,
// then 12 -> 0 at 0.5 m/s^2 and 3 s of standstill.
DriveCycle HillyCycle(const std::vector<std::pair<int, double>>& phases) {
  std::vector<double> v, grade;
  for (int k = 0; k <= 24; ++k) {
    v.push_back(0.5 * k);
    grade.push_back(0.0);
  }
  for (const auto& [duration, g] : phases) {
    for (int k = 0; k < duration; ++k) {
      v.push_back(12.0);
      grade.push_back(g);
    }
  }
  for (int k = 1; k <= 24; ++k) {
    v.push_back(12.0 - 0.5 * k);
    grade.push_back(0.0);
  }
  for (int k = 0; k < 3; ++k) {
    v.push_back(0.0);
    grade.push_back(0.0);
  }
  return MakeCycle(v, grade);
}

ModelParameters WideWindowModel() {
  ModelParameters wide = PaperModel();
  wide.battery.soc_min = 0.35;
  wide.battery.soc_max = 0.85;
  return wide;
}

std::pair<double, double> SocRange(const DpResult& r) {
  const auto [lo, hi] = std::minmax_element(r.trajectory.soc.begin(), r.trajectory.soc.end());
  return {*lo, *hi};
}

TEST(DpSolverMonotonicityTest, LargerMotorAndWiderWindowOnBuiltinCycle) {
  const DriveCycle cycle = BuiltinUrbanDeliveryCycle();
  DpOptions o;
  o.threads = 2;
  const DpResult base = Solve(Make(BaselineDesign()), cycle, o);
  ASSERT_EQ(base.termination, DpTermination::kOptimal);

  DesignVariables bigger = BaselineDesign();
  bigger.mot_tor = 1.3;
  bigger.motorp = 1.3;
  const DpResult motor = Solve(Make(bigger), cycle, o);
  ASSERT_EQ(motor.termination, DpTermination::kOptimal);

  const DpResult window = Solve(Make(BaselineDesign(), WideWindowModel()), cycle, o);
  ASSERT_EQ(window.termination, DpTermination::kOptimal);
  EXPECT_EQ(window.soc_nodes, 201);  // 0.5/0.0025 + 1, same spacing

  std::printf("[monotone] builtin: baseline %.10f g, motor x1.3 %.10f g (%+.4f %%), SOC window [0.35, 0.85] "
              "%.10f g (%+.3g %%)\n",
              base.objective_g, motor.objective_g, 100 * (motor.objective_g / base.objective_g - 1),
              window.objective_g, 100 * (window.objective_g / base.objective_g - 1));
  EXPECT_LE(motor.objective_g, base.objective_g * (1 + kMonotoneTol));
  EXPECT_LE(window.objective_g, base.objective_g * (1 + kMonotoneTol));
}

TEST(DpSolverMonotonicityTest, WiderWindowWhereTheWindowBinds) {
  DpOptions o;
  o.threads = 2;
  const Powertrain narrow = Make(BaselineDesign());
  const Powertrain wide = Make(BaselineDesign(), WideWindowModel());
  struct Case {
    const char* name;
    std::vector<std::pair<int, double>> phases;
  };
  // A 5 % descent fills the pack, a long flat then uses it (upper bound
  // binds); a long flat drains the pack first, the descent refills it
  // (lower bound binds).
  for (const Case& c : {Case{"descent + flat", {{300, -0.05}, {1200, 0.0}}},
                        Case{"flat + descent", {{1000, 0.0}, {300, -0.05}}}}) {
    SCOPED_TRACE(c.name);
    const DriveCycle cycle = HillyCycle(c.phases);
    const DpResult a = Solve(narrow, cycle, o);
    const DpResult b = Solve(wide, cycle, o);
    ASSERT_EQ(a.termination, DpTermination::kOptimal) << a.message;
    ASSERT_EQ(b.termination, DpTermination::kOptimal) << b.message;
    const auto [alo, ahi] = SocRange(a);
    const auto [blo, bhi] = SocRange(b);
    std::printf("[monotone] %s (%d stages): [0.4, 0.8] %.4f g (SOC %.4f..%.4f), [0.35, 0.85] %.4f g "
                "(SOC %.4f..%.4f), %+.2f %%\n",
                c.name, cycle.num_stages(), a.objective_g, alo, ahi, b.objective_g, blo, bhi,
                100 * (b.objective_g / a.objective_g - 1));
    // The narrow window binds (the test is not vacuous) ...
    EXPECT_TRUE(ahi > 0.8 - 1e-3 || alo < 0.4 + 1e-3);
    // ... and the wide one does better.
    EXPECT_LE(b.objective_g, a.objective_g * (1 + kMonotoneTol));
    EXPECT_LT(b.objective_g, a.objective_g);
  }
}

// -------------------------------------------------------------- infeasible

// mot_spd 2 (Ms = 4800 rpm = 502.7 rad/s) and i0 8: at 18 m/s gear 9 turns at
// 8*18/0.5 = 288 rad/s and gear 8 at 380 rad/s, above the engine's 272.3 rad/s,
// gear 7 at 507 rad/s is over the motor's speed: only electric drive, about
// (1256 + 1089 N)*18 m/s = 42 kW at the wheel, ~150 A from the pack, SOC
// -0.0007 per second. Cycle: 0 -> 16 m/s at 0.4 m/s^2 (40 s), -> 18 m/s at
// 0.1 m/s^2 (20 s), hold `hold_s`, brake at 0.5 m/s^2 (36 s), 5 s idle.
DriveCycle ElectricOnlyCruise(int hold_s) {
  std::vector<double> v;
  for (int k = 0; k <= 40; ++k) v.push_back(0.4 * k);
  for (int k = 1; k <= 20; ++k) v.push_back(16.0 + 0.1 * k);
  for (int k = 0; k < hold_s; ++k) v.push_back(18.0);
  for (int k = 1; k <= 36; ++k) v.push_back(std::max(0.0, 18.0 - 0.5 * k));
  for (int k = 0; k < 5; ++k) v.push_back(0.0);
  return MakeCycle(v);
}

DesignVariables FastMotorDesign() {
  DesignVariables d = BaselineDesign();
  d.mot_spd = 2.0;
  d.i0 = 8.0;
  return d;
}

TEST(DpSolverInfeasibleTest, ShortElectricCruiseIsFeasible) {
  // 20 s at 18 m/s drains ~0.014 of SOC, which the engine puts back before
  // (measured: OPTIMAL at every soc_step from 0.01 to 0.0003125).
  const Powertrain pt = Make(FastMotorDesign());
  const DriveCycle cycle = ElectricOnlyCruise(20);
  const DpOptions o;
  const DpResult r = Solve(pt, cycle, o);
  ASSERT_EQ(r.termination, DpTermination::kOptimal) << r.message;
  ExpectReplays(pt, cycle, o, r);
  // During the cruise the engine is off.
  for (int k = 62; k < 80; ++k) EXPECT_EQ(r.trajectory.fuel_rate_g_s[k], 0.0) << k;
}

// Regression (fixed): a feasible problem was reported INFEASIBLE at the default grid.
// Design FastMotorDesign(), cycle ElectricOnlyCruise(60) (158 stages), default
// DpOptions (161 stages). Measured with the same cycle: soc_step 0.01 and 0.005 give
// OPTIMAL (366.7 / 362.9 g, SOC_N 0.6049), 0.00125 / 0.000625 / 0.0003125
// give OPTIMAL (339.2 / 338.1 / 338.1 g, SOC_N 0.6000), and their
// trajectories replay through the model (ExpectReplays), so the problem is
// feasible. At soc_step 0.0025 the backward pass accepts the start
// (L_0(0.6) = -0.0049) but the forward pass stops with "forward pass: no
// feasible control at stage 41 (t = 41 s) from SOC 0.6314 in gear 9": at
// stage 40 it chose a control with interpolated L_41 = -5.8e-9, and at stage
// 41 the best control's interpolated L_42 is +8.1e-9 (a straightforward
// reference DP on the same tables gives the same numbers, so this is the
// method, not the vectorized kernel): the interpolated level set is
// optimistic by ~1e-8 where it is concave, and the forward pass treats any
// L > 0 as a dead end. Fix: the forward pass accepts a best level within
// kForwardLevelSlack = 1e-6 and judges the end exactly by SOC_N >= SOC_0.
TEST(DpSolverInfeasibleTest, NearBoundaryFeasibleCruiseIsFeasibleAtTheDefaultGrid) {
  const Powertrain pt = Make(FastMotorDesign());
  const DriveCycle cycle = ElectricOnlyCruise(60);
  const DpOptions o;
  const DpResult r = Solve(pt, cycle, o);
  EXPECT_EQ(r.termination, DpTermination::kOptimal) << r.message;
  if (r.termination == DpTermination::kOptimal) ExpectReplays(pt, cycle, o, r);
  // A finer grid shows the problem is feasible.
  DpOptions fine;
  fine.soc_step = 0.00125;
  const DpResult rf = Solve(pt, cycle, fine);
  ASSERT_EQ(rf.termination, DpTermination::kOptimal) << rf.message;
  ExpectReplays(pt, cycle, fine, rf);
}

TEST(DpSolverInfeasibleTest, LongElectricCruiseDrainsTheBatteryAndIsReported) {
  // 900 s at 18 m/s needs ~0.6 of SOC; the window holds 0.4.
  const Powertrain pt = Make(FastMotorDesign());
  const DriveCycle cycle = ElectricOnlyCruise(900);
  const DpResult r = Solve(pt, cycle);
  std::printf("[infeasible] %s; stage %d, band [%g, %g]\n", r.message.c_str(), r.infeasible_stage,
              r.feasible_soc_low, r.feasible_soc_high);
  EXPECT_EQ(r.termination, DpTermination::kInfeasible);
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(r.trajectory.size(), 0);
  EXPECT_TRUE(r.trajectory.soc.empty());
  // The first stage from the end that no SOC can pass lies in the cruise
  // (samples 60 .. 960), and the band after it is a real SOC interval.
  ASSERT_GE(r.infeasible_stage, 60);
  EXPECT_LT(r.infeasible_stage, 60 + 900);
  EXPECT_THAT(r.message, HasSubstr("stage " + std::to_string(r.infeasible_stage)));
  EXPECT_THAT(r.message, HasSubstr("SOC"));
  EXPECT_GE(r.feasible_soc_low, 0.4);
  EXPECT_LE(r.feasible_soc_low, r.feasible_soc_high);
  EXPECT_LE(r.feasible_soc_high, 0.8);
  // Through SolveDp it is a value, not an error.
  const StatusOr<DpResult> s = SolveDp(pt, cycle, DpOptions{});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->termination, DpTermination::kInfeasible);
}

TEST(DpSolverInfeasibleTest, DemandNoGearCanMeetIsInfeasible) {
  // 0 -> 4.5 m/s in one second (4.5 m/s^2, 16120*4.5 = 72.5 kN) from gear 1:
  // gear 1 at 2.25 m/s is 260 rad/s > Ms, gear 2 cannot deliver it.
  const Powertrain pt = Make(BaselineDesign());
  const DpResult r = Solve(pt, MakeCycle({0.0, 4.5, 4.5, 0.0}));
  EXPECT_EQ(r.termination, DpTermination::kInfeasible);
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(r.trajectory.size(), 0);
}

// ------------------------------------------------------------ initial gear

// From rest the initial gear is 1 (model spec section 3: "The initial gear
// is 1"), so stage 0 is driven in gear 1 or 2. A cycle that starts at 25 m/s
// cannot be driven from it: gear 1 turns at 25/0.5*12.11*4.769 = 2888 rad/s,
// gear 2 at 1927 rad/s, both above the motor's 2400 rpm = 251.3 rad/s; only
// gear 9, at 50*1.00*4.769 = 238.5 rad/s, is below. Such a cycle starts in the
// best gear at SOC_0 (DpInitialGear, dp_diagnosis.h): gear 9, from which the
// cruise needs no shift (from gear 8 it would pay beta = 0.5 g for one).
TEST(DpSolverInitialGearTest, ACycleStartingAt25MpsStartsInGearNine) {
  const Powertrain pt = Make(BaselineDesign());
  const DpResult r = Solve(pt, MakeCycle(std::vector<double>(31, 25.0)));
  ASSERT_EQ(r.termination, DpTermination::kOptimal) << r.message;
  EXPECT_EQ(r.initial_gear, 9);
  EXPECT_EQ(r.shifts, 0);
  ASSERT_EQ(r.trajectory.size(), 30);
  for (int k = 0; k < r.trajectory.size(); ++k) EXPECT_EQ(r.trajectory.gear[k], 9) << k;
  EXPECT_EQ(r.objective_g, r.fuel_g);
  EXPECT_GE(r.final_soc, 0.6 - 1e-9);
  // 40 m/s (144 km/h): even gear 9 turns at 80*4.769 = 381.5 rad/s > 251.3:
  // no gear drives any stage, and the diagnosis names the last (stage 29).
  const DpResult fast = Solve(pt, MakeCycle(std::vector<double>(31, 40.0)));
  EXPECT_EQ(fast.termination, DpTermination::kInfeasible);
  EXPECT_EQ(fast.infeasible_stage, 29) << fast.message;
  EXPECT_THAT(fast.message, ::testing::StartsWith("no control is feasible at stage 29 (t = 29 s, v = 144.0 km/h)"));
  EXPECT_EQ(fast.initial_gear, 0);
}

TEST(DpSolverInitialGearTest, TheSameCruiseReachedFromRestStartsInGearOne) {
  // 0 -> 25 m/s at 0.25 m/s^2 (100 s; at most ~190 kW at the wheel), then
  // 30 s at 25 m/s: feasible, and the trajectory leaves gear 1 at stage 0 by
  // at most one upshift and ends the cruise in gear 9.
  std::vector<double> v;
  for (int k = 0; k <= 100; ++k) v.push_back(0.25 * k);
  for (int k = 0; k < 30; ++k) v.push_back(25.0);
  const Powertrain pt = Make(BaselineDesign());
  const DpResult r = Solve(pt, MakeCycle(v));
  ASSERT_EQ(r.termination, DpTermination::kOptimal) << r.message;
  const DpTrajectory& tr = r.trajectory;
  EXPECT_EQ(tr.gear[0] - tr.shift[0], 1);
  EXPECT_EQ(r.initial_gear, 1);
  EXPECT_LE(tr.gear[0], 2);
  EXPECT_EQ(tr.gear.back(), 9);
}

// ------------------------------------------------------------ cancellation

TEST(DpSolverCancellationTest, CancelledTokenStopsTheSolve) {
  const Powertrain pt = Make(BaselineDesign());
  const DriveCycle cycle = SliceEndingStopped(BuiltinUrbanDeliveryCycle(), 300);
  CancellationToken token;
  token.Cancel();
  for (int threads : {1, 2}) {
    DpOptions o;
    o.threads = threads;
    DpSolver solver(o);
    const DpResult r = solver.Solve(pt, cycle, &token);
    EXPECT_EQ(r.termination, DpTermination::kCancelled) << threads;
    EXPECT_FALSE(r.message.empty());
    EXPECT_EQ(r.trajectory.size(), 0);
    // The same solver still solves afterwards.
    CancellationToken live;
    EXPECT_EQ(solver.Solve(pt, cycle, &live).termination, DpTermination::kOptimal);
  }
  const StatusOr<DpResult> s = SolveDp(pt, cycle, DpOptions{}, &token);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->termination, DpTermination::kCancelled);
}

// ------------------------------------------------------------------ SolveDp

TEST(SolveDpTest, RejectsBadOptions) {
  const Powertrain pt = Make(BaselineDesign());
  DpOptions o;
  o.soc_step = 0;
  const StatusOr<DpResult> r = SolveDp(pt, MakeCycle({0.0, 1.0, 0.0}), o);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(r.status().message(), HasSubstr("DpOptions::soc_step"));
  o = DpOptions{};
  o.threads = 0;
  EXPECT_THAT(SolveDp(pt, MakeCycle({0.0, 1.0, 0.0}), o).status().message(), HasSubstr("DpOptions::threads"));
}

TEST(SolveDpTest, RejectsACycleWhoseStepIsNotTs) {
  const Powertrain pt = Make(BaselineDesign());
  const DriveCycle cycle = MakeCycle({0.0, 1.0, 2.0, 1.0, 0.0}, {}, /*ts=*/2.0);
  const StatusOr<DpResult> r = SolveDp(pt, cycle, DpOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(r.status().message(), HasSubstr("time step"));
}

TEST(SolveDpTest, RejectsAnInvalidCycle) {
  const Powertrain pt = Make(BaselineDesign());
  DriveCycle cycle = MakeCycle({0.0, 1.0, 0.0});
  cycle.speed_mps[1] = std::numeric_limits<double>::quiet_NaN();
  const StatusOr<DpResult> r = SolveDp(pt, cycle, DpOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status(), StatusIs(StatusCode::kInvalidArgument));
}

TEST(SolveDpTest, SolvesLikeTheSolver) {
  const Powertrain pt = Make(BaselineDesign());
  const DriveCycle cycle = SliceEndingStopped(BuiltinUrbanDeliveryCycle(), 200);
  const StatusOr<DpResult> r = SolveDp(pt, cycle, DpOptions{});
  ASSERT_TRUE(r.ok());
  const DpResult direct = Solve(pt, cycle);
  EXPECT_EQ(r->termination, DpTermination::kOptimal);
  EXPECT_EQ(r->objective_g, direct.objective_g);
  EXPECT_EQ(r->trajectory.motor_torque_nm, direct.trajectory.motor_torque_nm);
}

TEST(DpSolverTest, TerminationNames) {
  EXPECT_STREQ(DpTerminationName(DpTermination::kOptimal), "OPTIMAL");
  EXPECT_STREQ(DpTerminationName(DpTermination::kInfeasible), "INFEASIBLE");
  EXPECT_STREQ(DpTerminationName(DpTermination::kCancelled), "CANCELLED");
}

TEST(DpSolverTest, FuelFigures) {
  // 832 g = 1 L of diesel over 10 km: 10 L/100 km; 1 L = 0.264172 gal,
  // 10 km = 6.213712 mi: 23.5215 mpg.
  EXPECT_NEAR(LitresPer100Km(832.0, 10.0, 0.832), 10.0, 1e-12);
  EXPECT_NEAR(MilesPerGallon(832.0, 10.0, 0.832), 23.521458, 1e-6);
  EXPECT_EQ(LitresPer100Km(100.0, 0.0, 0.832), 0.0);
  EXPECT_EQ(MilesPerGallon(0.0, 10.0, 0.832), 0.0);
}

// ------------------------------------------- cancellation from another thread

// Regression (fixed): cancelling a multi-threaded solve from another thread
// could deadlock it; the stop decision now lives in a per-stage slot.
// In the backward pass, thread 0 polls the token and stores `cancelled`
// before each stage's barrier; every thread loads `cancelled` right after the
// barrier and returns if set. A thread that is descheduled between leaving
// barrier k and that load can miss nothing at stage k but then read the flag
// that thread 0 has already set during stage k-1; it returns, and thread 0
// (and any other) spins in barrier k-1 forever. Reproduced with threads = 2
// and 3 on 2 cores: 200 stages of the built-in cycle, soc_step 0.01, a second
// thread calling Cancel() after 0-300 us; Solve() never returned after 68
// (threads = 2) and 84 (threads = 3) solves. Expected: every Solve() returns
// (CANCELLED, or OPTIMAL when the token fired after the backward pass), e.g.
// by deciding the stop once per stage at the barrier (the last thread to
// arrive reads the token) so that all threads see the same decision.
//
// Defined last (and in its own suite) so that, when it fails, the abandoned
// spinning threads do not slow the other tests of this executable.
// The solves run on a worker thread; a watchdog declares a deadlock when no
// solve has finished for 20 s (a solve takes a few ms), then abandons the
// worker (its closure holds a shared_ptr to the data it uses, so the spinning
// threads never touch freed memory) and fails. This bounds the failing run to ~20 s.
TEST(DpSolverCancellationRaceTest, CancelFromAnotherThreadMidSolveNeverDeadlocks) {
  struct Shared {
    Powertrain pt = Make(BaselineDesign());
    DriveCycle cycle;
    std::atomic<int> done{0};
    std::atomic<bool> finished{false};
    std::atomic<int> cancelled{0}, optimal{0}, other{0};
  };
  auto shared = std::make_shared<Shared>();
  {
    const DriveCycle full = BuiltinUrbanDeliveryCycle();
    DriveCycle& c = shared->cycle;
    c = full;
    c.time_s.resize(201);
    c.speed_mps.resize(201);
    c.grade.resize(201);
  }
  constexpr int kSolves = 600;
  std::thread worker([shared] {
    std::mt19937 rng(777);
    for (int i = 0; i < kSolves; ++i) {
      DpOptions o;
      o.threads = 2 + i % 2;
      o.soc_step = 0.01;
      // Every other pair with the error estimate: with 2 threads the second
      // one solves the coarse grid first and joins late (dp_backward_pass.h).
      o.error_estimate = i % 4 >= 2;
      DpSolver solver(o);
      CancellationToken token;
      const int delay_us = static_cast<int>(rng() % 300);
      std::thread canceller([&token, delay_us] {
        std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
        token.Cancel();
      });
      const DpResult r = solver.Solve(shared->pt, shared->cycle, &token);
      canceller.join();
      if (r.termination == DpTermination::kCancelled) {
        ++shared->cancelled;
      } else if (r.termination == DpTermination::kOptimal) {
        ++shared->optimal;
      } else {
        ++shared->other;
      }
      ++shared->done;
    }
    shared->finished = true;
  });
  int last = -1;
  auto last_progress = std::chrono::steady_clock::now();
  bool deadlocked = false;
  while (!shared->finished.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const int done = shared->done.load();
    if (done != last) {
      last = done;
      last_progress = std::chrono::steady_clock::now();
    } else if (std::chrono::steady_clock::now() - last_progress > std::chrono::seconds(20)) {
      deadlocked = true;
      break;
    }
  }
  if (deadlocked) {
    worker.detach();
    ADD_FAILURE() << "Solve() deadlocked after " << shared->done.load() << " of " << kSolves
                  << " solves cancelled from another thread";
    return;
  }
  worker.join();
  std::printf("[cancel] %d solves: %d cancelled, %d optimal, %d other\n", kSolves, shared->cancelled.load(),
              shared->optimal.load(), shared->other.load());
  EXPECT_EQ(shared->other.load(), 0);
  EXPECT_GT(shared->cancelled.load(), 0);
}

// ------------------------------------------------------- boundary bias

// A short urban cycle (630 s, a stop every ~45-60 s, peaks 30-50 km/h): the
// cycle on which the default grid lost about one SOC cell before the
// boundary extension (tools/dp_accuracy.py;
// docs/benchmarks/dp-boundary-bias.md). Baseline: 609.06 g at 0.0025 against 604.31 g at 0.0003125
// (+0.79 %) before, 606.86 g (+0.42 %) after. The rest is the interpolation's
// smoothing of the terminal kink (docs/benchmarks/numerical-diffusion.md), not a
// boundary loss: the bound asserted here is 0.5 %; the 0.25 % target is NOT met
// on this cycle.
DriveCycle ShortUrban() {
  const double peaks_kmh[5] = {30, 40, 50, 35, 45};
  std::vector<double> v(5, 0.0);
  for (int trip = 0; v.size() < 600; ++trip) {
    const double peak = peaks_kmh[trip % 5] / 3.6;
    double s = 0;
    while (s < peak) v.push_back(s = std::min(peak, s + 0.75));
    v.insert(v.end(), 20, peak);
    while (s > 0) v.push_back(s = std::max(0.0, s - 0.95));
    v.insert(v.end(), 10, 0.0);
  }
  return MakeCycle(v);
}

TEST(DpSolverBoundaryBiasTest, ShortUrbanDefaultGridIsWithinHalfAPercentOfTheFineGrid) {
  const DriveCycle cycle = ShortUrban();
  for (const DesignVariables& d : {BaselineDesign(), PaperOptimumDesign()}) {
    const Powertrain pt = Make(d);
    DpOptions fine;
    fine.soc_step = 0.0003125;
    const DpResult r = Solve(pt, cycle);
    const DpResult ref = Solve(pt, cycle, fine);
    ASSERT_EQ(r.termination, DpTermination::kOptimal) << r.message;
    ASSERT_EQ(ref.termination, DpTermination::kOptimal) << ref.message;
    std::printf("[bias] default %.2f g, fine %.2f g (%+.3f %%)\n", r.fuel_g, ref.fuel_g,
                100 * (r.fuel_g - ref.fuel_g) / ref.fuel_g);
    EXPECT_LE(std::abs(r.fuel_g - ref.fuel_g), 0.005 * ref.fuel_g);
  }
}

// --------------------------------------------------- grid error estimate

// DpResult::grid_error_estimate_g, by its definition (dp_solver.h): without
// the option the backward/forward gap alone; with it, that gap plus
// |fuel(2h) - fuel(h)|, fuel(2h) being a separate solve at twice the step.
// The fuel itself is bit-identical either way.
TEST(DpSolverErrorEstimateTest, IsTheGapPlusTheRichardsonTerm) {
  const DriveCycle cycle = ShortUrban();
  const Powertrain pt = Make(BaselineDesign());
  DpOptions fixed;  // one grid: the estimate's definition, without the span refinement
  fixed.min_span_cells = 0;
  DpOptions on = fixed;
  on.error_estimate = true;
  DpOptions coarse = fixed;
  coarse.soc_step = 2 * DpOptions{}.soc_step;
  const DpResult plain = Solve(pt, cycle, fixed);
  const DpResult with = Solve(pt, cycle, on);
  const DpResult twice = Solve(pt, cycle, coarse);
  ASSERT_EQ(with.termination, DpTermination::kOptimal) << with.message;
  EXPECT_EQ(with.fuel_g, plain.fuel_g);
  EXPECT_EQ(with.trajectory.soc, plain.trajectory.soc);
  EXPECT_GE(plain.grid_error_estimate_g, 0);
  EXPECT_EQ(plain.coarse_fuel_g, 0);
  EXPECT_EQ(with.coarse_fuel_g, twice.fuel_g);
  EXPECT_DOUBLE_EQ(with.grid_error_estimate_g,
                   plain.grid_error_estimate_g + std::abs(twice.fuel_g - plain.fuel_g));
  // A second solve with the same solver reuses its coarse solver: same figures.
  DpSolver solver(on);
  const DpResult a = solver.Solve(pt, cycle);
  const DpResult b = solver.Solve(pt, cycle);
  EXPECT_EQ(a.grid_error_estimate_g, b.grid_error_estimate_g);
  EXPECT_EQ(a.grid_error_estimate_g, with.grid_error_estimate_g);
  // Brackets the true error on this cycle (the fine grid as the truth).
  DpOptions fine = fixed;
  fine.soc_step = 0.0003125;
  EXPECT_LE(std::abs(plain.fuel_g - Solve(pt, cycle, fine).fuel_g), with.grid_error_estimate_g);
}

// The estimate and the fuel are the same bits for any thread count: one
// thread solves the coarse grid after the solve in the same workspace, two
// solve it concurrently (the second thread joins the backward pass late),
// three after the solve with all threads.
TEST(DpSolverErrorEstimateTest, SameBitsForAnyThreadCount) {
  const DriveCycle cycle = ShortUrban();
  const Powertrain pt = Make(BaselineDesign());
  DpOptions o;
  o.error_estimate = true;
  const DpResult one = Solve(pt, cycle, o);
  ASSERT_EQ(one.termination, DpTermination::kOptimal) << one.message;
  EXPECT_GT(one.coarse_fuel_g, 0);
  EXPECT_GT(one.estimate_s, 0);
  for (int threads : {2, 3}) {
    SCOPED_TRACE(threads);
    o.threads = threads;
    DpSolver solver(o);
    for (int repeat = 0; repeat < 2; ++repeat) {  // the second reuses both workspaces
      const DpResult r = solver.Solve(pt, cycle);
      ASSERT_EQ(r.termination, DpTermination::kOptimal) << r.message;
      EXPECT_EQ(r.fuel_g, one.fuel_g);
      EXPECT_EQ(r.coarse_fuel_g, one.coarse_fuel_g);
      EXPECT_EQ(r.grid_error_estimate_g, one.grid_error_estimate_g);
      EXPECT_EQ(r.trajectory.soc, one.trajectory.soc);
      EXPECT_GT(r.estimate_s, 0);
    }
  }
}

TEST(DpSolverErrorEstimateTest, NoSecondSolveAboveTheLargestStep) {
  DpOptions o;
  o.soc_step = 0.06;  // 2*0.06 > 0.1: the gap alone
  o.error_estimate = true;
  o.min_span_cells = 0;  // (a refined grid would have a second solve)
  const DpResult r = Solve(Make(BaselineDesign()), ShortUrban(), o);
  if (r.termination == DpTermination::kOptimal) {
    EXPECT_EQ(r.coarse_fuel_g, 0);
  }
}

// ----------------------------------------------------------- span refinement

// A stop-and-go trip (600 s): 40 s idles between creeps to 12 km/h (0.5 m/s^2
// up, 8 s at speed, 0.8 m/s^2 down). The baseline moves its SOC over a few
// cells of the default grid only.
DriveCycle StopAndGo() {
  std::vector<double> v(40, 0.0);
  while (v.size() < 600) {
    double s = 0;
    while (s < 12 / 3.6) v.push_back(s = std::min(12 / 3.6, s + 0.5));
    v.insert(v.end(), 8, s);
    while (s > 0) v.push_back(s = std::max(0.0, s - 0.8));
    v.insert(v.end(), 40, 0.0);
  }
  return MakeCycle(v);
}

double SocSpan(const DpResult& r) {
  const auto [lo, hi] = std::minmax_element(r.trajectory.soc.begin(), r.trajectory.soc.end());
  return *hi - *lo;
}

DpOptions FixedGrid() {
  DpOptions o;
  o.min_span_cells = 0;
  return o;
}

// DpOptions::min_span_cells: the first solve at 0.0025 spans fewer than 16
// cells, so the result is a second solve at step clamp(span/32, h/32, h/2)
// in a window of span + 2h around the first trajectory, SOC_0 on a node.
TEST(DpSpanRefinementTest, AShortSpanIsSolvedAgainOnAFinerGridAroundIt) {
  const Powertrain pt = Make(BaselineDesign());
  const DriveCycle cycle = StopAndGo();
  const DpResult first = Solve(pt, cycle, FixedGrid());
  ASSERT_EQ(first.termination, DpTermination::kOptimal) << first.message;
  const double h = first.soc_step, span = SocSpan(first);
  ASSERT_EQ(h, 0.0025);
  ASSERT_LT(span, 16 * h) << "the test cycle no longer has a short SOC span";
  EXPECT_FALSE(first.span_refined);

  const DpResult r = Solve(pt, cycle);  // the defaults refine
  ASSERT_EQ(r.termination, DpTermination::kOptimal) << r.message;
  EXPECT_TRUE(r.span_refined);
  EXPECT_EQ(r.unrefined_fuel_g, first.fuel_g);
  EXPECT_NEAR(r.soc_step, std::clamp(span / 32, h / 32, h / 2), 1e-15);
  const auto [lo, hi] = std::minmax_element(first.trajectory.soc.begin(), first.trajectory.soc.end());
  EXPECT_LE(r.soc_window_low, *lo - span - 2 * h + 1e-12);
  EXPECT_GE(r.soc_window_high, *hi + span + 2 * h - 1e-12);
  EXPECT_GE(r.soc_window_low, 0.4);
  EXPECT_LE(r.soc_window_high, 0.8);
  const double below = (0.6 - r.soc_window_low) / r.soc_step;  // SOC_0 on a node, an even one
  EXPECT_NEAR(below, 2 * std::round(below / 2), 1e-6);
  EXPECT_EQ(r.soc_nodes, std::lround((r.soc_window_high - r.soc_window_low) / r.soc_step) + 1);
  for (double soc : r.trajectory.soc) {
    EXPECT_GE(soc, r.soc_window_low + h);  // the window did not bind
    EXPECT_LE(soc, r.soc_window_high - h);
  }
  EXPECT_GE(r.evaluations, first.evaluations);  // both solves are counted
  EXPECT_LT(r.soc_nodes, first.soc_nodes);      // a narrow window: cheaper than the first solve

  // The window changes nothing but the cost: the battery's whole window at
  // the refined step gives the same fuel (to 0.05 %) with more nodes. (On
  // this cycle the fixed grids themselves scatter by ~0.8 % between 0.0003125
  // and 0.000039: 55.03 / 55.44 / 55.09 / 54.65 / 54.77 g, so no accuracy
  // against a fine grid is asserted here; tools/dp_accuracy.py measures it.)
  DpOptions full = FixedGrid();
  full.soc_step = r.soc_step;
  const DpResult whole = Solve(pt, cycle, full);
  ASSERT_EQ(whole.termination, DpTermination::kOptimal) << whole.message;
  std::printf("[span] first %.3f g (span %.5f), refined %.3f g at %.6g (%d nodes), whole window %.3f g (%d nodes)\n",
              first.fuel_g, span, r.fuel_g, r.soc_step, r.soc_nodes, whole.fuel_g, whole.soc_nodes);
  EXPECT_NEAR(r.fuel_g, whole.fuel_g, 5e-4 * whole.fuel_g);
  EXPECT_GT(whole.soc_nodes, 10 * r.soc_nodes);
}

// A trajectory that spans min_span_cells cells or more, or min_span_cells =
// 0, keeps the one solve at soc_step, bit for bit.
TEST(DpSpanRefinementTest, AWideSpanOrZeroCellsKeepsTheFixedGrid) {
  const Powertrain pt = Make(BaselineDesign());
  const DriveCycle wide = BuiltinUrbanDeliveryCycle();
  const DpResult fixed = Solve(pt, wide, FixedGrid());
  ASSERT_EQ(fixed.termination, DpTermination::kOptimal) << fixed.message;
  ASSERT_GE(SocSpan(fixed), 16 * fixed.soc_step);
  const DpResult r = Solve(pt, wide);
  EXPECT_FALSE(r.span_refined);
  EXPECT_EQ(r.fuel_g, fixed.fuel_g);
  EXPECT_EQ(r.trajectory.soc, fixed.trajectory.soc);
  EXPECT_EQ(r.unrefined_fuel_g, 0);
  EXPECT_EQ(r.soc_window_low, 0.4);
  EXPECT_EQ(r.soc_window_high, 0.8);

  const DpResult off = Solve(pt, StopAndGo(), FixedGrid());
  EXPECT_FALSE(off.span_refined);
  EXPECT_EQ(off.soc_nodes, 161);
}

// The refined result and its error estimate (a second solve at twice the
// refined step in the same window) are the same bits for 1, 2 and 3 threads.
TEST(DpSpanRefinementTest, SameBitsForAnyThreadCountWithTheEstimate) {
  const Powertrain pt = Make(BaselineDesign());
  const DriveCycle cycle = StopAndGo();
  DpOptions o;
  o.error_estimate = true;
  const DpResult one = Solve(pt, cycle, o);
  ASSERT_EQ(one.termination, DpTermination::kOptimal) << one.message;
  ASSERT_TRUE(one.span_refined);
  EXPECT_GT(one.coarse_fuel_g, 0);
  EXPECT_GE(one.grid_error_estimate_g, std::abs(one.coarse_fuel_g - one.fuel_g));
  for (int threads : {2, 3}) {
    SCOPED_TRACE(threads);
    o.threads = threads;
    DpSolver solver(o);
    for (int repeat = 0; repeat < 2; ++repeat) {
      const DpResult r = solver.Solve(pt, cycle);
      ASSERT_EQ(r.termination, DpTermination::kOptimal) << r.message;
      EXPECT_TRUE(r.span_refined);
      EXPECT_EQ(r.fuel_g, one.fuel_g);
      EXPECT_EQ(r.soc_step, one.soc_step);
      EXPECT_EQ(r.coarse_fuel_g, one.coarse_fuel_g);
      EXPECT_EQ(r.grid_error_estimate_g, one.grid_error_estimate_g);
      EXPECT_EQ(r.trajectory.soc, one.trajectory.soc);
    }
  }
}

// ------------------------------------------------------------------ goldens

// Bit-exact fuel of the default grid (DpOptions{}), recorded after the
// monotone cubic cost-to-go (kDpAlgorithmVersion 3; dp_grid.h):
//   build/tools/hevsize_engine/hevsize-engine evaluate --profile paper-2012
//       --design baseline|paper-optimum --cycle builtin|../shared/cycles/cwtvc.csv --json ("fuel_g")
// Before it (algorithm 2, the boundary extension alone): 2154.764112511298,
// 2209.079712212853, 3240.179788790809, 3237.0065795386854 g; before that
// (commit ba1bf56): 2155.7954643570824, 2209.2101744983911,
// 3242.0440638004461, 3237.5780737194709 g.
// Any change to these numbers is a change of the DP's result, not a refactor.
struct FuelGolden {
  const char* label;
  DesignVariables design;
  bool cwtvc;
  double fuel_g;
};

const FuelGolden kFuelGoldens[] = {
    {"baseline, builtin", BaselineDesign(), false, 0x1.0d83e460d0b60p+11},           // 2156.1216281963716
    {"paper optimum, builtin", PaperOptimumDesign(), false, 0x1.1425331f628f2p+11},  // 2209.16249055147
    {"baseline, C-WTVC", BaselineDesign(), true, 0x1.94fd339132a8fp+11},             // 3239.912544821687
    {"paper optimum, C-WTVC", PaperOptimumDesign(), true, 0x1.94a510a1c9a4dp+11},    // 3237.1582802713733
};

TEST(DpSolverGoldenTest, FuelIsBitIdenticalToTheRecordedGoldens) {
  const std::string cwtvc_path = ::hevsize::testing::SharedFile("cycles/cwtvc.csv");
  for (const FuelGolden& g : kFuelGoldens) {
    SCOPED_TRACE(g.label);
    DriveCycle cycle;
    if (g.cwtvc) {
      if (cwtvc_path.empty()) {
        std::printf("[golden] %s skipped: shared/cycles/cwtvc.csv not found\n", g.label);
        continue;
      }
      StatusOr<DriveCycle> c = ReadCycleCsv(cwtvc_path);
      ASSERT_TRUE(c.ok()) << c.status().ToString();
      cycle = *std::move(c);
    } else {
      cycle = BuiltinUrbanDeliveryCycle();
    }
    const DpResult r = Solve(Make(g.design), cycle);
    ASSERT_EQ(r.termination, DpTermination::kOptimal) << r.message;
    EXPECT_EQ(r.fuel_g, g.fuel_g) << std::hexfloat << r.fuel_g << " vs " << g.fuel_g;
  }
}

// Model spec section 13.2: with the TCO study's wear price the DP minimizes
// fuel + w * damage (w = 529 272 g/kWh * 18.75 kWh = 9.924e6 g per pack life
// for the baseline). Against the fuel-only DP on the same cycle it burns at
// least as much fuel and wears the pack no more, its combined objective is
// no worse than the fuel-only trajectory's priced the same way, and with
// the price 0 it is the fuel-only DP bit for bit (hevsize-2026's result).
TEST(DpSolverWearTest, PricingWearTradesFuelForPackLife) {
  const ModelParameters model = *ModelForProfile(kHevsize2027Profile);
  const Powertrain pt = Powertrain::Create(model, BaselineDesign()).value();
  const Powertrain old = Powertrain::Create(*ModelForProfile(kHevsize2026Profile), BaselineDesign()).value();
  const DriveCycle cycle = BuiltinUrbanDeliveryCycle();
  DpOptions fuel_only;
  DpOptions priced;
  priced.pack_wear_g_per_kwh = PackWearWeightGPerKwh(CostParameters{}, model);
  const DpResult a = DpSolver(fuel_only).Solve(pt, cycle);
  const DpResult b = DpSolver(priced).Solve(pt, cycle);
  const DpResult c = DpSolver(fuel_only).Solve(old, cycle);
  ASSERT_EQ(a.termination, DpTermination::kOptimal) << a.message;
  ASSERT_EQ(b.termination, DpTermination::kOptimal) << b.message;
  ASSERT_EQ(c.termination, DpTermination::kOptimal) << c.message;
  EXPECT_EQ(a.fuel_g, c.fuel_g);  // bit for bit: the price 0 is the paper's objective
  EXPECT_EQ(a.wear_cost_g, 0.0);
  const double w = priced.pack_wear_g_per_kwh * pt.battery().energy_kwh();
  EXPECT_NEAR(w, 9.92385542e6, 1.0);
  const double ts = model.time_step_s, cap = pt.battery().capacity_ah();
  const double da = ComputeBatteryWear(model.wear, a.trajectory.battery_current_a, cap, ts).damage;
  const double db = ComputeBatteryWear(model.wear, b.trajectory.battery_current_a, cap, ts).damage;
  // Fuel: not below the fuel-only DP's beyond the grid's error (on this
  // short trip the priced DP even finds 0.5 g less, inside the estimate).
  EXPECT_GE(b.fuel_g, a.fuel_g - (a.grid_error_estimate_g + b.grid_error_estimate_g));
  EXPECT_LT(db, 0.99 * da);
  // The DP's table cost of its trajectory is the exact damage priced, to the
  // table's accuracy (1e-3 relative at worst).
  EXPECT_NEAR(b.wear_cost_g, w * db, 1e-3 * w * db);
  EXPECT_NEAR(b.objective_g, b.fuel_g + priced.shift_penalty_g * b.shifts + b.wear_cost_g, 1e-9 * b.objective_g);
  // Optimality in the combined objective, up to the grid's error.
  const double combined_a = a.fuel_g + priced.shift_penalty_g * a.shifts + w * da;
  EXPECT_LE(b.objective_g, combined_a + b.grid_error_estimate_g + a.grid_error_estimate_g);
}

}  // namespace
}  // namespace hevsize::engine
