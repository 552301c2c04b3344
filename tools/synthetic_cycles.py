#!/usr/bin/env python3
# Copyright 2026 The hevsize Authors.
"""Synthetic drive cycles for the DP accuracy measurement (docs/benchmarks/held-out-designs.md).

Writes CSV files time_s,speed_mps[,grade] at Ts = 1 s into OUT_DIR
(default /tmp/hevsize-cycles):

  short_urban.csv   ~600 s, a stop about every 60 s, peaks 30-50 km/h
  stop_and_go.csv   ~900 s, short creeps (15-25 km/h) between long idles (40-90 s)
  hilly.csv         ~1200 s at 50-60 km/h over +-3 % grades (regeneration downhill)
  long_haul.csv     ~3600 s cruising at 80-90 km/h

Deterministic (fixed seed per cycle); pure standard library.
Usage: tools/synthetic_cycles.py [OUT_DIR]
"""
import math
import os
import random
import sys


def trapezoid(v_peak, accel, decel, cruise_s):
    """Speeds (m/s) of one trip from rest to rest, 1 s apart, ending at 0."""
    out = []
    v = 0.0
    while v < v_peak:
        v = min(v_peak, v + accel)
        out.append(v)
    out.extend([v_peak] * int(cruise_s))
    while v > 0:
        v = max(0.0, v - decel)
        out.append(v)
    return out


def short_urban():
    rng = random.Random(1)
    speeds = [0.0] * 5
    while len(speeds) < 600:
        peak = rng.uniform(30, 50) / 3.6
        trip = trapezoid(peak, rng.uniform(0.6, 0.9), rng.uniform(0.8, 1.1), rng.uniform(15, 30))
        speeds.extend(trip)
        speeds.extend([0.0] * int(rng.uniform(8, 15)))
    return speeds, None


def stop_and_go():
    rng = random.Random(2)
    speeds = [0.0] * 20
    while len(speeds) < 900:
        peak = rng.uniform(15, 25) / 3.6
        speeds.extend(trapezoid(peak, 0.5, 0.8, rng.uniform(5, 15)))
        speeds.extend([0.0] * int(rng.uniform(40, 90)))
    return speeds, None


def hilly():
    speeds, grades = [0.0] * 5, [0.0] * 5
    # Launch, cruise over rolling hills, stop.
    trip = trapezoid(55 / 3.6, 0.5, 0.8, 1150)
    for i, v in enumerate(trip):
        speeds.append(v)
        # +-3 % with a 300 s period (about 4.6 km of road per hill pair).
        grades.append(0.03 * math.sin(2 * math.pi * i / 300.0) if v > 5 else 0.0)
    speeds.extend([0.0] * 5)
    grades.extend([0.0] * 5)
    return speeds, grades


def long_haul():
    rng = random.Random(4)
    speeds = [0.0] * 5
    v = 0.0
    while v < 85 / 3.6:
        v = min(85 / 3.6, v + 0.4)
        speeds.append(v)
    target = 85 / 3.6
    while len(speeds) < 3540:
        if len(speeds) % 120 == 0:
            target = rng.uniform(80, 90) / 3.6
        v += max(-0.05, min(0.05, target - v))
        speeds.append(v)
    while v > 0:
        v = max(0.0, v - 0.6)
        speeds.append(v)
    speeds.extend([0.0] * 5)
    return speeds, None


CYCLES = {
    "short_urban": short_urban,
    "stop_and_go": stop_and_go,
    "hilly": hilly,
    "long_haul": long_haul,
}


def write(path, speeds, grades):
    with open(path, "w") as f:
        f.write("time_s,speed_mps" + (",grade" if grades else "") + "\n")
        for t, v in enumerate(speeds):
            if grades:
                f.write("%d,%.5f,%.5f\n" % (t, v, grades[t]))
            else:
                f.write("%d,%.5f\n" % (t, v))


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "/tmp/hevsize-cycles"
    os.makedirs(out, exist_ok=True)
    for name, gen in CYCLES.items():
        speeds, grades = gen()
        path = os.path.join(out, name + ".csv")
        write(path, speeds, grades)
        print(path, len(speeds), "s")


if __name__ == "__main__":
    main()
