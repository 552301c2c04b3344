// Copyright 2026 The hevsize Authors.
#include "engine/dp/dp_backward_pass.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "engine/common/check.h"
#include "engine/dp/dp_forward_pass.h"
#include "engine/dp/dp_threads.h"
#include "engine/powertrain/battery_wear.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define HEVSIZE_DP_AVX2 1
#include <immintrin.h>
#endif

namespace hevsize::engine {
namespace {

// Calls kernel(level_set_tag, wear_tag) with std::bool_constant tags for the
// four instantiations of a kernel template <bool kLevelSet, bool kWear>.
template <class K>
void DispatchKernel(bool level_set, bool wear, K&& kernel) {
  using T = std::true_type;
  using F = std::false_type;
  if (level_set) {
    wear ? kernel(T{}, T{}) : kernel(T{}, F{});
  } else {
    wear ? kernel(F{}, T{}) : kernel(F{}, F{});
  }
}

// DpBestControlBlock for one boundary method. Scratch: best/fallback arrays
// of the block (indexed by i). The inner loop has no data-dependent branch
// (selects only), so it pipelines well.
template <bool kLevelSet, bool kWear>
void BestControlBlock(const double* fuel, const double* power, int num_controls, const double* j_next,
                      const double* l_next, const double* ab_next, const DpGrid& g, const DpNodeArrays& na, int i0,
                      int i1, double* q_out,
                      double* l_out, double* best, double* fb_cost, double* fb_level, double* min_level) {
  for (int i = i0; i < i1; ++i) {
    best[i] = kDpUnreachableCost;
    fb_cost[i] = kDpUnreachableCost;
    fb_level[i] = kDpInf;
    min_level[i] = kDpInf;
  }
  const double lo = g.soc_min - kDpSocTolerance, hi = g.soc_max + kDpSocTolerance;
  const int last = g.nodes - 2;
  for (int c = 0; c < num_controls; ++c) {
    const double p = power[c], f = fuel[c];
    const double* r4 = p > 0 ? na.r4_dis : na.r4_chg;
    for (int i = i0; i < i1; ++i) {
      const double disc = na.voc2[i] - r4[i] * p;
      const double current = 2 * p / (na.voc[i] + std::sqrt(disc >= 0 ? disc : 0.0));
      const double next = na.soc[i] - current * g.soc_per_amp;
      // Bitwise & on purpose: no short-circuit branches in the hot loop.
      const bool valid = (disc >= 0) & (current <= g.current_max) & (current >= g.current_min) & (next >= lo) &
                         (next <= hi);
      // The stage cost: the fuel, plus the wear cost of the current when the
      // DP prices wear (an invalid candidate's current may be NaN: priced at 0).
      double fw = f;
      if constexpr (kWear) fw = f + InterpolateWearCost(g.wear_g, g.wear_last, g.wear_inv_step, valid ? current : 0.0);
      const double at = valid ? next : na.soc[i];
      double x = (at - g.soc_min) * g.inv_step;
      x = x > 0 ? x : 0.0;
      int j = static_cast<int>(x);
      j = j < last ? j : last;
      double w = x - j;
      w = w < 1 ? w : 1.0;
      double cost;
      if constexpr (kLevelSet) {
        // The cubic cost-to-go (DpInterpolateCubic, dp_grid.h).
        const double om = 1.0 - w;
        cost = fw + ((j_next[j] + w * (j_next[j + 1] - j_next[j])) + (w * om) * (om * ab_next[2 * j] +
                                                                                   w * ab_next[2 * j + 1]));
      } else {
        cost = fw + (j_next[j] + w * (j_next[j + 1] - j_next[j]));
      }
      double level;
      if constexpr (kLevelSet) {
        level = valid ? l_next[j] + w * (l_next[j + 1] - l_next[j]) : kDpInf;
      } else {
        level = valid & (cost < kDpFeasibleCostLimit) ? -1.0 : kDpInf;
      }
      const bool feasible = level <= 0;
      best[i] = feasible & (cost < best[i]) ? cost : best[i];
      const bool fallback = valid & !feasible &
                            ((level < fb_level[i]) | ((level == fb_level[i]) & (cost < fb_cost[i])));
      fb_cost[i] = fallback ? cost : fb_cost[i];
      fb_level[i] = fallback ? level : fb_level[i];
      min_level[i] = level < min_level[i] ? level : min_level[i];
    }
  }
  for (int i = i0; i < i1; ++i) {
    if (min_level[i] <= 0) {
      q_out[i] = best[i];
      l_out[i] = kLevelSet ? min_level[i] : -1.0;
    } else if (fb_level[i] < kDpInf && kLevelSet) {
      q_out[i] = fb_cost[i];
      l_out[i] = min_level[i];
    } else {
      q_out[i] = kDpUnreachableCost;
      l_out[i] = kLevelSet ? kDpHardInfeasibleLevel : 1.0;
    }
  }
}

// The boundary extension's bisection (DpExtendCostAcrossBoundary,
// dp_grid.h): SOC s of layer k, gear g is feasible when some gear h in
// {g-1, g, g+1} has a control whose interpolated level L_k+1 is <= 0 (the
// rule of the backward pass, evaluated by the scalar DpBestControl at s).
// Between a feasible node at `from` and an unreachable one at `to`, returns
// t in [0, 1) such that s = from + t*(to - from) was found feasible (after
// kBisections halvings; 0 when none was): the feasible part of the cell.
constexpr int kBisections = 8;

bool FeasibleAt(const Powertrain& pt, const StageControls& controls, int k, int g, int n_gears, const double* j_next,
                const double* l_next, const DpGrid& grid, double soc) {
  const Battery& battery = pt.battery();
  const double voc = battery.OpenCircuitVoltage(soc);
  const double r_dis = battery.Resistance(soc, 1.0), r_chg = battery.Resistance(soc, -1.0);
  for (int h = std::max(0, g - 1); h <= std::min(n_gears - 1, g + 1); ++h) {
    const StageGear& sg = controls.gear(k, h);
    if (sg.num_controls == 0) continue;
    int chosen;
    double current;
    const DpCandidate c = DpBestControl(true, controls.fuel_g(k, h), controls.battery_power_w(k, h), sg.num_controls,
                                        j_next + h * grid.nodes, l_next + h * grid.nodes, grid, soc, voc, r_dis, r_chg,
                                        &chosen, &current);
    if (chosen >= 0 && c.level <= 0) return true;
  }
  return false;
}

double FeasibleCellFraction(const Powertrain& pt, const StageControls& controls, int k, int g, int n_gears,
                            const double* j_next, const double* l_next, const DpGrid& grid, double from, double to) {
  double lo = 0, hi = 1;
  for (int it = 0; it < kBisections; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (FeasibleAt(pt, controls, k, g, n_gears, j_next, l_next, grid, from + mid * (to - from))) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

#ifdef HEVSIZE_DP_AVX2
// BestControlBlock with AVX2, 4 nodes per vector. Per node and control it
// performs exactly the scalar kernel's IEEE operations in the same order
// (sqrt, division, products and sums round the same in every lane), and it is
// compiled for "avx2" only, not "fma", so the compiler cannot contract a*b + c:
// results equal the scalar kernel's bit for bit on any CPU.
//
// The block is cut into chunks of kChunkVectors vectors. Per chunk, for each
// control c in order,
//   step 1 (independent per vector: the square-root and division units'
//          share, no branch, no load that depends on it) computes the battery
//          step and the grid cell j and weight w of the next SOC, and
//   step 2 (for control c - 1, whose step 1 is done, so its loads do not wait
//          for the divider) interpolates J and L and applies the level-set
//          rule to the nodes' best / fallback / least-level state.
// The skew lets the out-of-order core run step 2 while step 1's long
// square-root and division chains are in flight.
// Interpolation: J[j] and J[j+1] are adjacent, so one unaligned 128-bit load
// per lane fetches both, and two unpacks sort four such pairs into the
// vectors of J[j] and J[j+1] (a gather without the gather instruction).
constexpr int kChunkVectors = 4;

// (table[j_l], table[j_l + 1]) of the four lanes as two vectors.
__attribute__((target("avx2"))) inline void LoadPairs(const double* table, __m128i j, __m256d* lo, __m256d* hi) {
  const long long j01 = _mm_cvtsi128_si64(j), j23 = _mm_extract_epi64(j, 1);
  const int ja = static_cast<int>(j01), jb = static_cast<int>(j01 >> 32);
  const int jc = static_cast<int>(j23), jd = static_cast<int>(j23 >> 32);
  const __m256d a = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(table + ja)),
                                         _mm_loadu_pd(table + jc), 1);  // t[j0], t[j0+1], t[j2], t[j2+1]
  const __m256d b = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(table + jb)),
                                         _mm_loadu_pd(table + jd), 1);  // t[j1], t[j1+1], t[j3], t[j3+1]
  *lo = _mm256_unpacklo_pd(a, b);
  *hi = _mm256_unpackhi_pd(a, b);
}

template <bool kLevelSet, bool kWear>
__attribute__((target("avx2"))) void BestControlBlockAvx2(const double* fuel, const double* power,
                                                          int num_controls, const double* j_next,
                                                          const double* l_next, const double* ab_next,
                                                          const DpGrid& g,
                                                          const DpNodeArrays& na, int i0, int i1, double* q_out,
                                                          double* l_out) {
  const __m256d v_lo = _mm256_set1_pd(g.soc_min - kDpSocTolerance);
  const __m256d v_hi = _mm256_set1_pd(g.soc_max + kDpSocTolerance);
  const __m256d v_soc_min = _mm256_set1_pd(g.soc_min);
  const __m256d v_inv_step = _mm256_set1_pd(g.inv_step);
  const __m256d v_cmax = _mm256_set1_pd(g.current_max);
  const __m256d v_cmin = _mm256_set1_pd(g.current_min);
  const __m256d v_spa = _mm256_set1_pd(g.soc_per_amp);
  const __m256d v_zero = _mm256_setzero_pd();
  const __m256d v_one = _mm256_set1_pd(1.0);
  const __m256d v_inf = _mm256_set1_pd(kDpInf);
  const __m256d v_unreachable = _mm256_set1_pd(kDpUnreachableCost);
  const __m256d v_feasible_limit = _mm256_set1_pd(kDpFeasibleCostLimit);
  const __m256d v_minus_one = _mm256_set1_pd(-1.0);
  const __m256d v_hard = _mm256_set1_pd(kLevelSet ? kDpHardInfeasibleLevel : 1.0);
  const __m128i v_last = _mm_set1_epi32(g.nodes - 2);
  const __m128i v_int_zero = _mm_setzero_si128();
  // The wear cost table (kWear): InterpolateWearCost per lane, bit for bit.
  const __m256d v_sign = _mm256_set1_pd(-0.0);
  const __m256d v_wear_inv = _mm256_set1_pd(g.wear_inv_step);
  const __m128i v_wear_last = _mm_set1_epi32(g.wear_last);

  // Step 1's results, double-buffered by control parity.
  __m128i js[2][kChunkVectors];
  __m256d ws[2][kChunkVectors], valids[2][kChunkVectors], wears[2][kChunkVectors];
  __m256d st_best[kChunkVectors], st_fb_cost[kChunkVectors], st_min[kChunkVectors];
  int first[kChunkVectors];
  // Vectors of the block; the last one overlaps its predecessor when the
  // block is not a multiple of 4 (its nodes get the same values again: each
  // is a pure function of the node) and never leaves [i0, i1).
  const int n_vectors = (i1 - i0 + 3) / 4;
  for (int v0 = 0; v0 < n_vectors; v0 += kChunkVectors) {
    const int nv = std::min(kChunkVectors, n_vectors - v0);
    for (int v = 0; v < nv; ++v) {
      const int b = i0 + 4 * (v0 + v);
      first[v] = b + 4 <= i1 ? b : i1 - 4;
      st_best[v] = v_unreachable;
      st_fb_cost[v] = v_unreachable;
      st_min[v] = v_inf;
    }
    for (int c = 0; c <= num_controls; ++c) {
      if (c < num_controls) {
        // Step 1 of control c: battery step (eq. 2.6), limits, grid cell.
        const int slot = c & 1;
        const double p = power[c];
        const __m256d v_p = _mm256_set1_pd(p);
        const __m256d v_two_p = _mm256_set1_pd(2 * p);
        const double* r4_table = p > 0 ? na.r4_dis : na.r4_chg;
        for (int v = 0; v < nv; ++v) {
          const int i = first[v];
          const __m256d soc = _mm256_loadu_pd(na.soc + i);
          const __m256d disc =
              _mm256_sub_pd(_mm256_loadu_pd(na.voc2 + i), _mm256_mul_pd(_mm256_loadu_pd(r4_table + i), v_p));
          const __m256d voc = _mm256_loadu_pd(na.voc + i);
          __m256d current, next;
          if (p != 0 || _mm256_movemask_pd(_mm256_cmp_pd(voc, v_zero, _CMP_GT_OQ)) != 0xF) {
            // sqrt(disc) rather than the scalar kernel's sqrt(disc >= 0 ? disc
            // : 0): equal where disc >= 0; where disc < 0 the current is NaN,
            // fails current <= I_max as the scalar kernel's disc >= 0 fails,
            // and the invalid candidate's values are never used.
            current = _mm256_div_pd(v_two_p, _mm256_add_pd(voc, _mm256_sqrt_pd(disc)));
            next = _mm256_sub_pd(soc, _mm256_mul_pd(current, v_spa));
          } else {
            // P = +-0 and V_oc > 0: disc = V_oc^2 >= 0, the current
            // 2P/(V_oc + sqrt(disc)) is +-0 (only compared with the limits)
            // and SOC - (+-0)*Ts/C_b = SOC, bit for bit, without the square
            // root and the division.
            current = v_zero;
            next = soc;
          }
          __m256d valid = _mm256_cmp_pd(current, v_cmax, _CMP_LE_OQ);
          valid = _mm256_and_pd(valid, _mm256_cmp_pd(current, v_cmin, _CMP_GE_OQ));
          valid = _mm256_and_pd(valid, _mm256_cmp_pd(next, v_lo, _CMP_GE_OQ));
          valid = _mm256_and_pd(valid, _mm256_cmp_pd(next, v_hi, _CMP_LE_OQ));
          // x > 0 ? x : 0 and w < 1 ? w : 1 are exactly max(x, 0), min(w, 1).
          // The scalar kernel interpolates an invalid candidate at its own
          // SOC; its cost and level never reach a result (level inf, and a
          // fallback only among valid candidates), so here it is interpolated
          // at its next SOC, with j clamped into the table (a huge x converts
          // to INT_MIN).
          const __m256d x = _mm256_max_pd(_mm256_mul_pd(_mm256_sub_pd(next, v_soc_min), v_inv_step), v_zero);
          const __m128i j = _mm_max_epi32(_mm_min_epi32(_mm256_cvttpd_epi32(x), v_last), v_int_zero);
          js[slot][v] = j;
          ws[slot][v] = _mm256_min_pd(_mm256_sub_pd(x, _mm256_cvtepi32_pd(j)), v_one);
          valids[slot][v] = valid;
          if constexpr (kWear) {
            // |valid ? current : 0| * inv_step; j = min(int(x), last); w = min(x - j, 1).
            const __m256d amps = _mm256_andnot_pd(v_sign, _mm256_and_pd(valid, current));
            const __m256d xw = _mm256_mul_pd(amps, v_wear_inv);
            const __m128i jw = _mm_min_epi32(_mm256_cvttpd_epi32(xw), v_wear_last);
            const __m256d ww = _mm256_min_pd(_mm256_sub_pd(xw, _mm256_cvtepi32_pd(jw)), v_one);
            __m256d w0, w1;
            LoadPairs(g.wear_g, jw, &w0, &w1);
            wears[slot][v] = _mm256_add_pd(w0, _mm256_mul_pd(ww, _mm256_sub_pd(w1, w0)));
          }
        }
      }
      if (c > 0) {
        // Step 2 of control c - 1: interpolation and the level-set rule.
        const int slot = (c - 1) & 1;
        const __m256d f_stage = _mm256_set1_pd(fuel[c - 1]);
        for (int v = 0; v < nv; ++v) {
          __m256d f = f_stage;
          if constexpr (kWear) f = _mm256_add_pd(f_stage, wears[slot][v]);
          const __m128i j = js[slot][v];
          const __m256d w = ws[slot][v], valid = valids[slot][v];
          __m256d j0, j1;
          LoadPairs(j_next, j, &j0, &j1);
          // f + (J0 + w*(J1 - J0)), in that order; level set: the cubic
          // f + ((J0 + w*(J1 - J0)) + (w*(1 - w))*((1 - w)*a + w*b)).
          const __m256d lin = _mm256_add_pd(j0, _mm256_mul_pd(w, _mm256_sub_pd(j1, j0)));
          __m256d cost;
          if constexpr (kLevelSet) {
            __m256d a, b;
            LoadPairs(ab_next, _mm_add_epi32(j, j), &a, &b);
            const __m256d om = _mm256_sub_pd(v_one, w);
            const __m256d corr = _mm256_mul_pd(_mm256_mul_pd(w, om),
                                               _mm256_add_pd(_mm256_mul_pd(om, a), _mm256_mul_pd(w, b)));
            cost = _mm256_add_pd(f, _mm256_add_pd(lin, corr));
          } else {
            cost = _mm256_add_pd(f, lin);
          }
          __m256d level;
          if constexpr (kLevelSet) {
            __m256d l0, l1;
            LoadPairs(l_next, j, &l0, &l1);
            level = _mm256_blendv_pd(v_inf, _mm256_add_pd(l0, _mm256_mul_pd(w, _mm256_sub_pd(l1, l0))), valid);
          } else {
            level = _mm256_blendv_pd(v_inf, v_minus_one,
                                     _mm256_and_pd(valid, _mm256_cmp_pd(cost, v_feasible_limit, _CMP_LT_OQ)));
          }
          const __m256d feasible = _mm256_cmp_pd(level, v_zero, _CMP_LE_OQ);
          // feasible & cost < best ? cost : best, as min(feasible ? cost : inf, best).
          st_best[v] = _mm256_min_pd(_mm256_add_pd(cost, _mm256_andnot_pd(feasible, v_inf)), st_best[v]);
          const __m256d min_level = st_min[v];
          if constexpr (kLevelSet) {
            // The fallback (least level, then least cost, among the valid
            // infeasible candidates) matters only in a node without a
            // feasible candidate, where every valid candidate is infeasible
            // and has a finite level, and every invalid one level inf. There
            // the scalar rule's fallback level is the running least level,
            // so the fallback cost follows (level, cost) < (least level so
            // far, fallback cost); an invalid candidate can only set it
            // before the first valid one, which then replaces it.
            // As selects: level < least ? cost : level == least ? (cost <
            // fb ? cost : fb) : fb, with costs finite and >= 0, is
            // min(level <= least ? cost : inf, level < least ? inf : fb).
            const __m256d lower = _mm256_cmp_pd(level, min_level, _CMP_LT_OQ);
            const __m256d candidate =
                _mm256_add_pd(cost, _mm256_andnot_pd(_mm256_cmp_pd(level, min_level, _CMP_LE_OQ), v_inf));
            st_fb_cost[v] = _mm256_min_pd(candidate, _mm256_add_pd(st_fb_cost[v], _mm256_and_pd(lower, v_inf)));
          }
          st_min[v] = _mm256_min_pd(level, min_level);  // level < min ? level : min
        }
      }
    }
    for (int v = 0; v < nv; ++v) {
      const __m256d min_level = st_min[v];
      const __m256d reach = _mm256_cmp_pd(min_level, v_zero, _CMP_LE_OQ);
      __m256d q = v_unreachable, l = v_hard;
      if constexpr (kLevelSet) {
        // A finite least level: some valid candidate, so a fallback.
        const __m256d has_fb = _mm256_cmp_pd(min_level, v_inf, _CMP_LT_OQ);
        q = _mm256_blendv_pd(q, st_fb_cost[v], has_fb);
        l = _mm256_blendv_pd(l, min_level, has_fb);
        l = _mm256_blendv_pd(l, min_level, reach);
      } else {
        l = _mm256_blendv_pd(l, v_minus_one, reach);
      }
      q = _mm256_blendv_pd(q, st_best[v], reach);
      _mm256_storeu_pd(q_out + first[v], q);
      _mm256_storeu_pd(l_out + first[v], l);
    }
  }
}
#endif  // HEVSIZE_DP_AVX2

#ifdef HEVSIZE_DP_AVX2
// DpCubicRow (dp_grid.h) with AVX2, 4 cells per vector, bit for bit: the
// same sums, products, compares and selects per cell (min/max with
// std::min/std::max's operand order, which only matters for equal values,
// and those are the same double). Cells whose stencil leaves the row get
// (0, 0) as there.
// A usable node (DpCubicNode) per lane of j[i..i+3], l[i..i+3].
__attribute__((target("avx2"))) inline __m256d CubicUsable(const double* j, const double* l, int i) {
  return _mm256_and_pd(_mm256_cmp_pd(_mm256_loadu_pd(l + i), _mm256_setzero_pd(), _CMP_LE_OQ),
                       _mm256_cmp_pd(_mm256_loadu_pd(j + i), _mm256_set1_pd(kDpFeasibleCostLimit), _CMP_LT_OQ));
}

// DpLimitedSlope(dm, dp) per lane.
__attribute__((target("avx2"))) inline __m256d CubicSlope(__m256d dm, __m256d dp) {
  const __m256d zero = _mm256_setzero_pd();
  const __m256d c = _mm256_mul_pd(_mm256_set1_pd(0.5), _mm256_add_pd(dm, dp));
  const __m256d dm2 = _mm256_mul_pd(_mm256_set1_pd(2.0), dm), dp2 = _mm256_mul_pd(_mm256_set1_pd(2.0), dp);
  const __m256d up = _mm256_min_pd(dp2, _mm256_min_pd(c, dm2));    // std::min(std::min(2dm, c), 2dp)
  const __m256d down = _mm256_max_pd(dp2, _mm256_max_pd(c, dm2));  // std::max(std::max(2dm, c), 2dp)
  const __m256d pick = _mm256_blendv_pd(down, up, _mm256_cmp_pd(dm, zero, _CMP_GT_OQ));
  return _mm256_and_pd(pick, _mm256_cmp_pd(_mm256_mul_pd(dm, dp), zero, _CMP_GT_OQ));  // else +0
}

__attribute__((target("avx2"))) void CubicRowAvx2(const double* j, const double* l, int nodes, int c0, int c1,
                                                  double* ab, double* scratch) {
  const int v0 = std::max(c0, 1), v1 = std::min(c1, nodes - 2);  // cells with c - 1 >= 0, c + 2 < nodes
  if (v1 - v0 < 4) {
    DpCubicRow(j, l, nodes, c0, c1, ab, scratch);
    return;
  }
  for (int c = c0; c < v0; ++c) ab[2 * c] = ab[2 * c + 1] = 0.0;
  for (int c = v1; c < c1; ++c) ab[2 * c] = ab[2 * c + 1] = 0.0;
  for (int b = v0; b < v1; b += 4) {
    const int c = b + 4 <= v1 ? b : v1 - 4;  // the last vector may overlap its predecessor
    const __m256d jm = _mm256_loadu_pd(j + c - 1), j0 = _mm256_loadu_pd(j + c);
    const __m256d j1 = _mm256_loadu_pd(j + c + 1), j2 = _mm256_loadu_pd(j + c + 2);
    const __m256d ok = _mm256_and_pd(_mm256_and_pd(CubicUsable(j, l, c - 1), CubicUsable(j, l, c)),
                                      _mm256_and_pd(CubicUsable(j, l, c + 1), CubicUsable(j, l, c + 2)));
    const __m256d dm = _mm256_sub_pd(j0, jm), d = _mm256_sub_pd(j1, j0), dp = _mm256_sub_pd(j2, j1);
    const __m256d a = _mm256_and_pd(ok, _mm256_sub_pd(CubicSlope(dm, d), d));
    const __m256d bb = _mm256_and_pd(ok, _mm256_sub_pd(d, CubicSlope(d, dp)));
    const __m256d lo = _mm256_unpacklo_pd(a, bb), hi = _mm256_unpackhi_pd(a, bb);  // a0 b0 a2 b2, a1 b1 a3 b3
    _mm256_storeu_pd(ab + 2 * c, _mm256_permute2f128_pd(lo, hi, 0x20));
    _mm256_storeu_pd(ab + 2 * c + 4, _mm256_permute2f128_pd(lo, hi, 0x31));
  }
}
#endif  // HEVSIZE_DP_AVX2

// DpCubicRow with the kernel's instruction set.
void CubicRow(DpKernel kernel, const double* j, const double* l, int nodes, int c0, int c1, double* ab,
              double* scratch) {
#ifdef HEVSIZE_DP_AVX2
  if (kernel == DpKernel::kAvx2) {
    CubicRowAvx2(j, l, nodes, c0, c1, ab, scratch);
    return;
  }
#endif
  DpCubicRow(j, l, nodes, c0, c1, ab, scratch);
}

// The shift step of one stage for nodes [i0, i1): for gear g, the best by
// DpBetter of staying (q, lq of g), then g-1, then g+1 with cost + beta, and
// the level (level set) the least of the three. Branch-free.
void ShiftBlockScalar(bool level_set, const double* q, const double* lq, int n_gears, int n_nodes, double beta,
                      int i0, int i1, double* __restrict jk, double* __restrict lk) {
  for (int g = 0; g < n_gears; ++g) {
    const double* q_own = q + g * n_nodes;
    const double* l_own = lq + g * n_nodes;
    const double* q_lo = g > 0 ? q + (g - 1) * n_nodes : nullptr;
    const double* l_lo = g > 0 ? lq + (g - 1) * n_nodes : nullptr;
    const double* q_hi = g + 1 < n_gears ? q + (g + 1) * n_nodes : nullptr;
    const double* l_hi = g + 1 < n_gears ? lq + (g + 1) * n_nodes : nullptr;
    double* __restrict jg = jk + g * n_nodes;
    double* __restrict lg = lk + g * n_nodes;
    for (int i = i0; i < i1; ++i) {
      double best_cost = q_own[i], best_level = l_own[i], min_level = best_level;
      for (int s = 0; s < 2; ++s) {
        const double* qh = s == 0 ? q_lo : q_hi;
        if (qh == nullptr) continue;
        const double cost = qh[i] + beta, level = (s == 0 ? l_lo : l_hi)[i];
        // DpBetter(cost, level, best_cost, best_level), without branches.
        const bool f = level <= 0, bf = best_level <= 0;
        const bool better = (f & !bf) | (f & bf & (cost < best_cost)) |
                            (!f & !bf & ((level < best_level) | ((level == best_level) & (cost < best_cost))));
        best_cost = better ? cost : best_cost;
        best_level = better ? level : best_level;
        min_level = level < min_level ? level : min_level;  // std::min(min_level, level)
      }
      jg[i] = best_cost;
      lg[i] = level_set ? min_level : best_level;
    }
  }
}

#ifdef HEVSIZE_DP_AVX2
// ShiftBlockScalar with AVX2, 4 nodes per vector (selects and one sum per
// node, as there). The last vector overlaps its predecessor when the block
// is not a multiple of 4 and rewrites the same values.
__attribute__((target("avx2"))) void ShiftBlockAvx2(bool level_set, const double* q, const double* lq, int n_gears,
                                                    int n_nodes, double beta, int i0, int i1, double* jk,
                                                    double* lk) {
  const __m256d v_beta = _mm256_set1_pd(beta);
  const __m256d v_zero = _mm256_setzero_pd();
  for (int g = 0; g < n_gears; ++g) {
    const double* q_own = q + g * n_nodes;
    const double* l_own = lq + g * n_nodes;
    double* jg = jk + g * n_nodes;
    double* lg = lk + g * n_nodes;
    for (int b = i0; b < i1; b += 4) {
      const int i = b + 4 <= i1 ? b : i1 - 4;
      __m256d best_cost = _mm256_loadu_pd(q_own + i), best_level = _mm256_loadu_pd(l_own + i);
      __m256d min_level = best_level;
      for (int h = g - 1; h <= g + 1; h += 2) {
        if (h < 0 || h >= n_gears) continue;
        const __m256d cost = _mm256_add_pd(_mm256_loadu_pd(q + h * n_nodes + i), v_beta);
        const __m256d level = _mm256_loadu_pd(lq + h * n_nodes + i);
        const __m256d f = _mm256_cmp_pd(level, v_zero, _CMP_LE_OQ);
        const __m256d bf = _mm256_cmp_pd(best_level, v_zero, _CMP_LE_OQ);
        const __m256d cheaper = _mm256_cmp_pd(cost, best_cost, _CMP_LT_OQ);
        const __m256d lower = _mm256_or_pd(_mm256_cmp_pd(level, best_level, _CMP_LT_OQ),
                                           _mm256_and_pd(_mm256_cmp_pd(level, best_level, _CMP_EQ_OQ), cheaper));
        // f & !bf | f & bf & cheaper | !f & !bf & lower
        const __m256d better = _mm256_or_pd(
            _mm256_and_pd(f, _mm256_or_pd(_mm256_andnot_pd(bf, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))),
                                          cheaper)),
            _mm256_andnot_pd(_mm256_or_pd(f, bf), lower));
        best_cost = _mm256_blendv_pd(best_cost, cost, better);
        best_level = _mm256_blendv_pd(best_level, level, better);
        min_level = _mm256_min_pd(level, min_level);  // level < min ? level : min
      }
      _mm256_storeu_pd(jg + i, best_cost);
      _mm256_storeu_pd(lg + i, level_set ? min_level : best_level);
    }
  }
}
#endif  // HEVSIZE_DP_AVX2

void ShiftBlock(DpKernel kernel, bool level_set, const double* q, const double* lq, int n_gears, int n_nodes,
                double beta, int i0, int i1, double* jk, double* lk) {
#ifdef HEVSIZE_DP_AVX2
  if (kernel == DpKernel::kAvx2 && i1 - i0 >= 4) {
    ShiftBlockAvx2(level_set, q, lq, n_gears, n_nodes, beta, i0, i1, jk, lk);
    return;
  }
#endif
  ShiftBlockScalar(level_set, q, lq, n_gears, n_nodes, beta, i0, i1, jk, lk);
}

// Block [t*n/T, (t+1)*n/T) of n items for thread t of T.
int BlockStart(int n, int t, int threads) { return static_cast<int>(static_cast<std::int64_t>(n) * t / threads); }

}  // namespace

const char* DpKernelName(DpKernel kernel) {
  switch (kernel) {
    case DpKernel::kScalar: return "scalar";
    case DpKernel::kAvx2: return "avx2";
  }
  return "unknown";
}

bool DpKernelAvailable(DpKernel kernel) {
  if (kernel == DpKernel::kScalar) return true;
#ifdef HEVSIZE_DP_AVX2
  static const bool avx2 = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return avx2;
#else
  return false;
#endif
}

DpKernel DpActiveKernel() {
  static const DpKernel active = [] {
    const char* env = std::getenv("HEVSIZE_DP_KERNEL");
    if (env != nullptr && std::strcmp(env, "scalar") == 0) return DpKernel::kScalar;
    return DpKernelAvailable(DpKernel::kAvx2) ? DpKernel::kAvx2 : DpKernel::kScalar;
  }();
  return active;
}

void DpBestControlBlockWith(DpKernel kernel, bool level_set, const double* fuel, const double* power,
                            int num_controls, const double* j_next, const double* l_next, const double* ab_next,
                            const DpGrid& grid, const DpNodeArrays& nodes, int i0, int i1, double* q_out,
                            double* l_out, double* scratch) {
  HEVSIZE_CHECK(DpKernelAvailable(kernel)) << "DP kernel " << DpKernelName(kernel) << " not available on this CPU";
  HEVSIZE_CHECK(!level_set || ab_next != nullptr) << "the level-set kernel needs the cubic cells of J_k+1";
  if (i1 <= i0) return;
#ifdef HEVSIZE_DP_AVX2
  // The AVX2 kernel needs at least one full vector of nodes in the block.
  if (kernel == DpKernel::kAvx2 && i1 - i0 >= 4) {
    auto avx2 = [&](auto level_set_tag, auto wear_tag) {
      BestControlBlockAvx2<decltype(level_set_tag)::value, decltype(wear_tag)::value>(
          fuel, power, num_controls, j_next, l_next, ab_next, grid, nodes, i0, i1, q_out, l_out);
    };
    DispatchKernel(level_set, grid.wear_g != nullptr, avx2);
    return;
  }
#endif
  const int n = grid.nodes;
  auto scalar = [&](auto level_set_tag, auto wear_tag) {
    BestControlBlock<decltype(level_set_tag)::value, decltype(wear_tag)::value>(
        fuel, power, num_controls, j_next, l_next, ab_next, grid, nodes, i0, i1, q_out, l_out, scratch, scratch + n,
        scratch + 2 * n, scratch + 3 * n);
  };
  DispatchKernel(level_set, grid.wear_g != nullptr, scalar);
}

void DpCubicRowWith(DpKernel kernel, const double* j, const double* l, int nodes, int c0, int c1, double* ab,
                    double* scratch) {
  HEVSIZE_CHECK(DpKernelAvailable(kernel)) << "DP kernel " << DpKernelName(kernel) << " not available on this CPU";
  CubicRow(kernel, j, l, nodes, c0, c1, ab, scratch);
}

void DpBestControlBlock(bool level_set, const double* fuel, const double* power, int num_controls,
                        const double* j_next, const double* l_next, const double* ab_next, const DpGrid& grid,
                        const DpNodeArrays& nodes, int i0, int i1, double* q_out, double* l_out, double* scratch) {
  DpBestControlBlockWith(DpActiveKernel(), level_set, fuel, power, num_controls, j_next, l_next, ab_next, grid, nodes,
                         i0, i1, q_out, l_out, scratch);
}

namespace {

// One run of RunDpBackwardPass: its inputs, the state its threads share (the
// late joiner's handshake, the stop decisions, the barrier, the setup's
// progress) and one member function per step. Work(t) is thread t's part.
class BackwardPass {
 public:
  BackwardPass(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& options, DpWorkspace& ws,
               const CancellationToken* cancel, const std::function<void()>* before_joining);

  // Runs Work(t) on threads 1 .. T-1 and Work(0) on the caller's; returns
  // after all are done.
  DpBackwardPassResult Run();

 private:
  void Stage(int k, int t, int active);
  void BestControls(int k, int t, int g0, int g1);
  void ExtendAcrossBoundary(int k, int t, int i0, int i1, int g0, int g1);
  bool Stages(int t, int active, int from, int to);
  void TerminalLayer(int i0, int i1);
  void LateSetup();
  void WaitReady(int k);
  void Work(int t);
  void LateJoinerWork(int t);

  const Powertrain& pt_;
  const DriveCycle& cycle_;
  DpWorkspace& ws_;
  const CancellationToken* const cancel_;
  const std::function<void()>* const before_joining_;
  const bool level_set_;
  const DpGrid& grid_;
  const DpNodeArrays nodes_;
  const int n_stages_, n_gears_, n_nodes_, n_threads_;
  const double soc0_;
  const double beta_;
  const StageControls& controls_;  // built by the setup unless ready
  const DpKernel kernel_;
  // Late joiner (dp_backward_pass.h): after its setup (LateSetup), thread 1
  // runs *before_joining while thread 0 alone does the stages; thread 0 looks
  // at `arrived_` before each stage and, once thread 1 is there, publishes the
  // stage from which both share the nodes (join_stage_; -2: finished or
  // stopped without it). Before that stage no barrier is needed.
  const bool late_;
  std::atomic<bool> arrived_{false};
  std::atomic<int> join_stage_;
  // Stage k's stop decision lives in slot k % 2: thread 0 writes it before
  // the stage's barrier, everyone reads it after. A slow thread still reading
  // stage k's slot cannot see thread 0's write for stage k-1 (the other
  // slot), and thread 0 cannot get further ahead without the slow thread.
  std::atomic<bool> stop_slot_[2] = {false, false};
  std::atomic<bool> cancelled_{false};
  SpinBarrier barrier_;
  const std::chrono::steady_clock::time_point start_;
  const bool fresh_;
  const bool build_stages_;
  std::chrono::steady_clock::time_point setup_end_;
  // Two threads: start the second one off the first one's CPU (LeaveCpu,
  // dp_threads.h; with more threads the futex barrier spreads them).
  const int first_cpu_;
  // The late joiner's setup: the lowest stage whose tables are ready
  // (LateSetup stores it with release, WaitReady loads it with acquire).
  std::atomic<int> ready_from_;
};

BackwardPass::BackwardPass(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& options,
                           DpWorkspace& ws, const CancellationToken* cancel,
                           const std::function<void()>* before_joining)
    : pt_(pt),
      cycle_(cycle),
      ws_(ws),
      cancel_(cancel),
      before_joining_(before_joining),
      level_set_(options.boundary == DpBoundaryMethod::kLevelSet),
      grid_(ws.grid()),
      nodes_(ws.node_arrays()),
      n_stages_(ws.stages()),
      n_gears_(ws.gears()),
      n_nodes_(ws.nodes()),
      n_threads_(ws.threads()),
      soc0_(pt.params().battery.soc_initial),
      beta_(options.shift_penalty_g),
      controls_(std::as_const(ws).controls()),
      kernel_(DpActiveKernel()),
      late_(before_joining != nullptr && n_threads_ == 2),
      join_stage_(late_ ? -1 : n_stages_),
      barrier_(n_threads_),
      start_(std::chrono::steady_clock::now()),
      fresh_(ws.tables_fresh()),
      build_stages_(!ws.stage_tables_ready()),
      setup_end_(start_),
      first_cpu_(n_threads_ == 2 ? CurrentCpu() : -1),
      ready_from_(n_stages_ + 1) {}

// One stage k computed by thread t of `active` threads: its nodes [i0, i1)
// of layer k and their cubic cells. Level set: the nodes it computes
// besides its own, so that the boundary extension and the cubic cells of
// its block need no other thread's values (one barrier per stage): its
// cubic cells [i0, i1) read the extended layer at [i0 - 1, i1 + 2), whose
// extension reads the shift minimum at two nodes either side. The ghost
// nodes' values are the same pure functions of layer k+1 as their owner's,
// so the bits do not depend on the thread count; they are computed, never
// stored in the layer.
void BackwardPass::Stage(int k, int t, int active) {
  const int i0 = BlockStart(n_nodes_, t, active), i1 = BlockStart(n_nodes_, t + 1, active);
  const int g0 = level_set_ ? std::max(0, i0 - 3) : i0;  // kernel and shift: [g0, g1)
  const int g1 = level_set_ ? std::min(n_nodes_, i1 + 4) : i1;
  BestControls(k, t, g0, g1);
  if (!level_set_) {
    // Shift: 3-way minimum over neighbouring gears.
    ShiftBlock(kernel_, level_set_, ws_.q(t), ws_.lq(t), n_gears_, n_nodes_, beta_, i0, i1, ws_.value(k),
               ws_.level(k));
    return;
  }
  ExtendAcrossBoundary(k, t, i0, i1, g0, g1);
}

// The kernel's part of stage k for thread t: every gear's best control at
// nodes [g0, g1), into the thread's q and lq.
void BackwardPass::BestControls(int k, int t, int g0, int g1) {
  double* q = ws_.q(t);
  double* lq = ws_.lq(t);
  double* sc = ws_.scratch(t);
  const double* j_next = ws_.value(k + 1);
  const double* l_next = ws_.level(k + 1);
  const double* ab_next = ws_.cubic(k + 1);
  for (int g = 0; g < n_gears_; ++g) {
    const StageGear& sg = controls_.gear(k, g);
    double* qg = q + g * n_nodes_;
    double* lg = lq + g * n_nodes_;
    if (sg.num_controls == 0) {
      for (int i = g0; i < g1; ++i) {
        qg[i] = kDpUnreachableCost;
        lg[i] = level_set_ ? kDpHardInfeasibleLevel : 1.0;
      }
      continue;
    }
    const double* fuel = controls_.fuel_g(k, g);
    const double* power = controls_.battery_power_w(k, g);
    const double* jg = j_next + g * n_nodes_;
    const double* lgn = l_next + g * n_nodes_;
    DpBestControlBlockWith(kernel_, level_set_, fuel, power, sg.num_controls, jg, lgn,
                           level_set_ ? ab_next + 2 * g * n_nodes_ : nullptr, grid_, nodes_, g0, g1, qg, lg, sc);
  }
}

// Level set, after BestControls: the shift step (3-way minimum over
// neighbouring gears), the boundary extension
// (DpExtendCostAcrossBoundary in dp_grid.h) and the cubic cells of layer k
// (DpCubicRow), on thread t's nodes and ghosts: shift minimum at [g0, g1),
// extension at [x0, x1), then layer k's own nodes [i0, i1) and their cells.
void BackwardPass::ExtendAcrossBoundary(int k, int t, int i0, int i1, int g0, int g1) {
  const int x0 = std::max(0, i0 - 1), x1 = std::min(n_nodes_, i1 + 2);  // extension: [x0, x1)
  double* sc = ws_.scratch(t);
  const double* j_next = ws_.value(k + 1);
  const double* l_next = ws_.level(k + 1);
  double* jk = ws_.value(k);
  double* lk = ws_.level(k);
  double* sj = ws_.shifted_value(t);
  double* sl = ws_.shifted_level(t);
  double* xj = ws_.extended_value(t);
  double* xl = ws_.extended_level(t);
  ShiftBlock(kernel_, level_set_, ws_.q(t), ws_.lq(t), n_gears_, n_nodes_, beta_, g0, g1, sj, sl);
  double* ab = ws_.cubic(k);
  for (int g = 0; g < n_gears_; ++g) {
    const int r = g * n_nodes_;
    auto fraction = [&](int i, int n) {
      return FeasibleCellFraction(pt_, controls_, k, g, n_gears_, j_next, l_next, grid_, nodes_.soc[n],
                                  nodes_.soc[i]);
    };
    DpExtendCostAcrossBoundary(sj + r, sl + r, n_nodes_, x0, x1, fraction, xj + r, xl + r);
    std::copy(xj + r + i0, xj + r + i1, jk + r + i0);
    std::copy(xl + r + i0, xl + r + i1, lk + r + i0);
    CubicRow(kernel_, xj + r, xl + r, n_nodes_, i0, i1, ab + 2 * r, sc);
  }
}

// Stages `from` .. `to` by thread t of `active`: one barrier per stage when
// several share it; true when stopped (cancelled).
bool BackwardPass::Stages(int t, int active, int from, int to) {
  for (int k = from; k >= to; --k) {
    Stage(k, t, active);
    if (t == 0) {
      const bool stop = cancel_ != nullptr && cancel_->cancelled();
      stop_slot_[k % 2].store(stop, std::memory_order_relaxed);
      if (stop) cancelled_.store(true, std::memory_order_relaxed);
    }
    if (active > 1) barrier_.Wait();
    if (stop_slot_[k % 2].load(std::memory_order_relaxed)) return true;
  }
  return false;
}

// The terminal layer's nodes [i0, i1): J_N = 0; L_N = SOC_0 - SOC (level
// set) or +-1 (naive); its cubic cells are linear (J_N is constant).
void BackwardPass::TerminalLayer(int i0, int i1) {
  if (level_set_) {
    double* ab = ws_.cubic(n_stages_);
    for (int g = 0; g < n_gears_; ++g) {
      std::fill(ab + 2 * (g * n_nodes_ + i0), ab + 2 * (g * n_nodes_ + i1), 0.0);
    }
  }
  double* jn = ws_.value(n_stages_);
  double* ln = ws_.level(n_stages_);
  for (int g = 0; g < n_gears_; ++g) {
    for (int i = i0; i < i1; ++i) {
      const bool ok = nodes_.soc[i] >= soc0_ - kDpSocTolerance;
      jn[g * n_nodes_ + i] = level_set_ || ok ? 0.0 : kDpUnreachableCost;
      ln[g * n_nodes_ + i] = level_set_ ? soc0_ - nodes_.soc[i] : (ok ? -1.0 : 1.0);
    }
  }
}

// Late joiner: thread 1 does the setup ahead of thread 0, which starts the
// stages as soon as the top ones are ready (the setup is off thread 0's
// path, the solve's critical path: the shared stages after the join scale
// poorly on machines with slow cross-CPU latency, docs/design/dp.md#threads). Chunk by chunk from the top down, thread 1 maps the fresh
// value/level pages of the chunk's layers (DpWorkspace::PopulateTables: no
// value written), builds its stages' tables and publishes the lowest stage
// ready (ready_from_: release; thread 0 waits for stage k's with acquire), so
// that thread 0 neither builds tables nor takes a page fault, nor waits for
// one that thread 1 takes at the same time.
void BackwardPass::LateSetup() {
  constexpr int kLateChunk = 32;
  for (int hi = n_stages_ + 1; hi > 0;) {  // layers [lo, hi)
    const int lo = std::max(0, hi - kLateChunk);
    if (fresh_) ws_.PopulateTables(lo, hi);
    if (build_stages_) ws_.controls().BuildStages(pt_, cycle_, lo, std::min(hi, n_stages_));
    ready_from_.store(lo, std::memory_order_release);
    hi = lo;
  }
}

// Thread 1 readies stages ~20x faster than they run.
void BackwardPass::WaitReady(int k) {
  SpinUntil([&] { return k >= ready_from_.load(std::memory_order_acquire); });
}

void BackwardPass::Work(int t) {
  if (t == 1) LeaveCpu(first_cpu_);
  if (late_) {
    LateJoinerWork(t);
    return;
  }
  // Every thread shares the setup: its share of the fresh pages, mapped in
  // parallel before anyone writes a table value, of the stage tables and of
  // the terminal layer.
  const int i0 = BlockStart(n_nodes_, t, n_threads_), i1 = BlockStart(n_nodes_, t + 1, n_threads_);
  if (fresh_) {
    ws_.TouchTables(t, n_threads_);
    if (n_threads_ > 1) barrier_.Wait();
  }
  if (build_stages_) {
    ws_.controls().BuildStages(pt_, cycle_, BlockStart(n_stages_, t, n_threads_),
                               BlockStart(n_stages_, t + 1, n_threads_));
  }
  TerminalLayer(i0, i1);
  if (n_threads_ > 1) barrier_.Wait();
  if (t == 0) setup_end_ = std::chrono::steady_clock::now();
  Stages(t, n_threads_, n_stages_ - 1, 0);
}

// Work(t) with a late joiner (two threads).
void BackwardPass::LateJoinerWork(int t) {
  if (t == 1) {
    LateSetup();
    (*before_joining_)();
    arrived_.store(true, std::memory_order_release);
    int from;  // thread 0 is at most one stage away
    SpinUntil([&] { return (from = join_stage_.load(std::memory_order_acquire)) != -1; });
    if (from >= 0) Stages(1, 2, from, 0);
    return;
  }
  // Thread 0: the terminal layer, then the stages alone until thread 1
  // arrives.
  WaitReady(n_stages_ - 1);
  TerminalLayer(0, n_nodes_);
  setup_end_ = std::chrono::steady_clock::now();
  for (int k = n_stages_ - 1; k >= 0; --k) {
    WaitReady(k);
    if (arrived_.load(std::memory_order_acquire)) {
      join_stage_.store(k, std::memory_order_release);  // layer k+1 is complete
      Stages(0, 2, k, 0);
      return;
    }
    if (Stages(0, 1, k, k)) break;
  }
  join_stage_.store(-2, std::memory_order_release);  // finished (or stopped) alone
}

DpBackwardPassResult BackwardPass::Run() {
  {
    std::vector<std::thread> pool;
    pool.reserve(n_threads_ - 1);
    for (int t = 1; t < n_threads_; ++t) pool.emplace_back(&BackwardPass::Work, this, t);
    Work(0);
    for (std::thread& th : pool) th.join();
  }
  ws_.ClearTablesFresh();
  ws_.SetStageTablesReady();
  DpBackwardPassResult result;
  std::int64_t evaluations = 0;
  for (int k = 0; k < n_stages_; ++k) {
    for (int g = 0; g < n_gears_; ++g) evaluations += controls_.gear(k, g).num_controls;
  }
  result.evaluations = evaluations * n_nodes_;
  result.cancelled = cancelled_.load();
  result.setup_s = std::chrono::duration<double>(setup_end_ - start_).count();
  result.joined_at_stage = join_stage_.load();
  return result;
}

}  // namespace

DpBackwardPassResult RunDpBackwardPass(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& options,
                                       DpWorkspace& ws, const CancellationToken* cancel,
                                       const std::function<void()>* before_joining) {
  HEVSIZE_CHECK(before_joining == nullptr || ws.threads() == 2) << "a late joiner needs exactly 2 threads";
  return BackwardPass(pt, cycle, options, ws, cancel, before_joining).Run();
}

}  // namespace hevsize::engine
