// Copyright 2026 The hevsize Authors.
//
// The backward pass's kernels (declared in engine/dp/dp_backward_pass.h):
// the best control per node (scalar and AVX2, with and without the wear
// cost), the cubic cells of a layer and the shift step, and the kernel
// selection. The orchestration of the pass (threads, stages, the boundary
// extension) is dp_backward_pass.cc.
#include "engine/dp/dp_backward_pass.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <type_traits>

#include "engine/common/check.h"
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

void DpShiftBlockWith(DpKernel kernel, bool level_set, const double* q, const double* lq, int n_gears,
                      int n_nodes, double beta, int i0, int i1, double* jk, double* lk) {
#ifdef HEVSIZE_DP_AVX2
  if (kernel == DpKernel::kAvx2 && i1 - i0 >= 4) {
    ShiftBlockAvx2(level_set, q, lq, n_gears, n_nodes, beta, i0, i1, jk, lk);
    return;
  }
#endif
  ShiftBlockScalar(level_set, q, lq, n_gears, n_nodes, beta, i0, i1, jk, lk);
}

}  // namespace hevsize::engine
