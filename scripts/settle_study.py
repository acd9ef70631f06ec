#!/usr/bin/python3
"""Settle study (docs/roughness.md): frames the cumulative mean of the per-frame variance
needs to stay within 10 % of its final value, per run directory and scale.

Usage: settle_study.py RUN_DIR... (each holds the series.csv of one `roughscan run`).
Reads est_std_Smm (this frame's std per scale S mm), forms the running mean of the
variance over the frames with a measurement, and prints, per scale, the first frame count
from which the std of that mean stays within 10 % of its value at the end of the run.
"""
import csv
import math
import os
import sys


def settle_frames(values, tolerance=0.10):
    """values: per-frame variances (finite). Returns (frames to settle, final std)."""
    means = []
    total = 0.0
    for i, v in enumerate(values):
        total += v
        means.append(math.sqrt(total / (i + 1)))
    final = means[-1]
    settle = len(means)
    for i in range(len(means) - 1, -1, -1):
        if abs(means[i] - final) > tolerance * final:
            break
        settle = i + 1
    return settle, final


def main(dirs):
    rows = []
    for d in dirs:
        with open(os.path.join(d, "series.csv")) as f:
            data = list(csv.DictReader(f))
        scales = [k[len("est_std_"):-2] for k in data[0] if k.startswith("est_std_")]
        result = {}
        for s in scales:
            vals = []
            for r in data:
                v = r["est_std_%smm" % s]
                if v not in ("", "nan"):
                    x = float(v)
                    if math.isfinite(x):
                        vals.append(x * x)
            result[s] = settle_frames(vals) if vals else (None, float("nan"))
        rows.append((os.path.basename(d.rstrip("/")), result, scales))
    scales = rows[0][2]
    print("run," + ",".join("settle_%smm" % s for s in scales) + "," +
          ",".join("final_std_%smm" % s for s in scales))
    for name, result, _ in rows:
        print(name + "," + ",".join(str(result[s][0]) for s in scales) + "," +
              ",".join("%.6g" % result[s][1] for s in scales))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
