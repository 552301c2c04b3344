#!/usr/bin/env python3
# Copyright 2026 The hevsize Authors.
"""DP grid accuracy and the grid error estimate over designs x cycles (docs/benchmarks/grid-error-estimate.md).

For every design and cycle: `hevsize-engine convergence --json` at the default
grid (0.0025) and a fine reference grid (default 0.0003125; 0.000078125 for
cycles of at most 1000 samples, the short synthetic ones and hhddt_transient,
where it is cheap and 0.0003125 is not converged), and
`hevsize-engine evaluate --json` at the default grid for its
grid_error_estimate_g. Prints a table: default fuel, reference fuel, error
(default - reference) in g and %, the estimate, and whether the estimate
brackets the true error (|true| <= estimate). The summary lines give the
largest |error| in %, the bracketing rate and the pairs within 0.25 % (by
design).

Usage: tools/dp_accuracy.py [--engine BIN] [--fine STEP] [--profile P]
                            [--designs a;b;..] [--cycles-dir DIR]
Designs: the six the cubic cost-to-go was chosen on, then four held-out ones
(TUNED_DESIGNS, HELD_OUT_DESIGNS below); the summary counts both sets apart.
Cycles: every CSV of --cycles-dir (default ../shared/cycles), builtin, and
the synthetic cycles of tools/synthetic_cycles.py (generated into a temp dir).
A pair whose design fails its performance constraints on the cycle (e.g. the
65 mph grade cruise, whose achievable trace falls short by more than 1 %) is
listed as such and not counted.
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
# The six designs the cubic cost-to-go was chosen on (algorithm 3), then four
# held-out ones added on 2026-12-22 that played no part in that choice: the
# default study's optimum (docs/design/study.md#the-default-study-today), a larger pack
# (bat_ah 1.3; bat_num and bat_ah 1.3) and a smaller motor (motorp 0.8).
TUNED_DESIGNS = "baseline;bat_ah=0.5;bat_ah=0.5,bat_num=0.5;paper-optimum;vdscale=1.15;i0=4.2"
HELD_OUT_DESIGNS = ("mot_tor=0.811,mot_spd=1.236,motorp=1.213,vdscale=1.127,sscale=1.2,bat_num=0.973,bat_ah=0.937,"
                    "i0=3.534;bat_ah=1.3;bat_num=1.3,bat_ah=1.3;motorp=0.8")
DEFAULT_DESIGNS = TUNED_DESIGNS + ";" + HELD_OUT_DESIGNS


def run_json(args):
    out = subprocess.run(args, check=True, stdout=subprocess.PIPE, text=True).stdout
    return json.loads(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--engine", default=os.path.join(HERE, "..", "build", "tools", "hevsize_engine", "hevsize-engine"))
    ap.add_argument("--fine", default="0.0003125")
    ap.add_argument("--fine-short", default="0.000078125",
                    help="the reference of cycles of at most --short-samples samples (cheap there; on "
                         "stop_and_go the grids 0.0003125 .. 0.000078125 still differ by up to 0.3 %%)")
    ap.add_argument("--short-samples", type=int, default=1000)
    ap.add_argument("--profile", default="hevsize-2026")
    ap.add_argument("--designs", default=DEFAULT_DESIGNS)
    ap.add_argument("--min-span-cells", type=int, default=16,
                    help="DpOptions::min_span_cells of the default column (0: the fixed grid)")
    ap.add_argument("--cycles-dir", default=os.path.join(HERE, "..", "..", "shared", "cycles"))
    a = ap.parse_args()

    tmp = tempfile.mkdtemp(prefix="hevsize-acc-")
    subprocess.run([sys.executable, os.path.join(HERE, "synthetic_cycles.py"), tmp], check=True,
                   stdout=subprocess.DEVNULL)
    cycles = ["builtin"]
    cycles += sorted(glob.glob(os.path.join(a.cycles_dir, "*.csv")))
    cycles += sorted(glob.glob(os.path.join(tmp, "*.csv")))

    print("| design | cycle | fixed grid 0.0025 [g] | default [g] | its step | fuel at 2x its step [g] | "
          "reference [g] | error [g] | error [%%] | estimate [g] | brackets |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    worst, pairs, bracketed = 0.0, 0, 0
    within = {}  # design -> [pairs within 0.25 %, pairs]
    parts = []  # (|true error|, |fuel(2h) - fuel(h)|, gap) per pair
    for design in a.designs.split(";"):
        for cycle in cycles:
            name = os.path.splitext(os.path.basename(cycle))[0]
            common = ["--design", design, "--cycle", cycle, "--profile", a.profile]
            samples = 1 << 30  # the built-in cycle: the default reference
            if cycle != "builtin":
                with open(cycle) as f:
                    samples = sum(1 for _ in f) - 1  # rows below the header
            fine = a.fine_short if samples <= a.short_samples else a.fine
            conv = run_json([a.engine, "convergence", *common, "--soc-steps", "0.0025," + fine, "--json"])
            runs = conv["runs"]
            if not all(r["feasible"] for r in runs):
                print("| %s | %s | infeasible | | | | | | |" % (design, name))
                continue
            ev = run_json([a.engine, "evaluate", *common, "--min-span-cells", str(a.min_span_cells), "--json"])
            if not ev.get("feasible"):
                print("| %s | %s | %s | | | | | | | | |" % (design, name, ev.get("message", "infeasible")))
                continue
            est = ev["grid_error_estimate_g"]
            f2h = ev.get("coarse_fuel_g", float("nan"))
            fixed, f0, f1 = runs[0]["fuel_g"], ev["fuel_g"], runs[1]["fuel_g"]
            step = "%.3g%s" % (ev["grid"]["soc_step"], " (span)" if ev.get("span_refined") else "")
            err = f0 - f1
            rel = 100 * err / f1
            ok = abs(err) <= est
            pairs += 1
            bracketed += ok
            worst = max(worst, abs(rel))
            w = within.setdefault(design, [0, 0])
            w[0] += abs(rel) <= 0.25
            w[1] += 1
            parts.append((abs(err), abs(f2h - f0), est - abs(f2h - f0)))
            print("| %s | %s | %.2f | %.2f | %s | %.2f | %.2f | %+.2f | %+.3f | %.2f | %s |" %
                  (design, name, fixed, f0, step, f2h, f1, err, rel, est, "yes" if ok else "no"))
    print()
    print("pairs %d, largest |error| %.3f %%, estimate brackets the error in %d (%.0f %%)" %
          (pairs, worst, bracketed, 100.0 * bracketed / max(pairs, 1)))
    print("within 0.25 %%: %d of %d pairs; by design: %s" %
          (sum(w[0] for w in within.values()), sum(w[1] for w in within.values()),
           ", ".join("%s %d/%d" % (d, w[0], w[1]) for d, w in within.items())))
    for label, names in (("tuned", TUNED_DESIGNS), ("held-out", HELD_OUT_DESIGNS)):
        ws = [within[d] for d in names.split(";") if d in within]
        if ws:
            print("  %s designs: %d of %d pairs within 0.25 %%" % (label, sum(w[0] for w in ws), sum(w[1] for w in ws)))
    # Other weightings of the same two terms, for the record (docs/benchmarks/grid-error-estimate.md).
    for fs in (1.0, 1.25, 2.0, 3.0):
        n = sum(1 for e, r, g in parts if e <= fs * r + g)
        m = sum(1 for e, r, g in parts if e <= fs * r)
        print("  Fs = %.2f: Fs*|f(2h)-f(h)| + gap brackets %d (%.0f %%); Fs*|f(2h)-f(h)| alone %d (%.0f %%)" %
              (fs, n, 100.0 * n / max(len(parts), 1), m, 100.0 * m / max(len(parts), 1)))
    gap_only = sum(1 for e, r, g in parts if e <= g)
    print("  gap alone brackets %d (%.0f %%)" % (gap_only, 100.0 * gap_only / max(len(parts), 1)))


if __name__ == "__main__":
    main()
