#!/usr/bin/env python3
"""Noise floor, corrected sigma and 95 % intervals of runs against their truth
(docs/roughness.md, "Noise floor, corrected sigma and error bars").

For each run folder (report.json + series.csv) prints, per scale: the true std, the
uncorrected and corrected relative errors, the noise floor, whether the corrected 95 %
interval covers the truth and whether the scale is an upper bound; then the height-noise
estimators against the noise the truth implies, s_implied^2 = (V_uncorrected - V_true) /
((n - 2) / n), averaged over the scales 20-50 mm, and the height RMSE against the truth.
Ends with the summary the issue asks for: worst |corrected error| at scales >= 20 mm and
the coverage over (scale, run) pairs.

    /usr/bin/python3 scripts/noise_study.py out/noise_coarse_s1 out/noise_coarse_s2 ...

With --table NAME, prints instead one row of docs/roughness.md's table "What the correction
does to each shipped surface" over the runs given (the seeds of one surface). With --seed-rows,
one row per run of the coarse-relief table of "Targets": corrected (uncorrected) error per
scale, coverage at >= 20 mm, the frames left out as outliers per scale (report key
corrected_rejected_frames; absent, so 0, in reports before it).
"""
import argparse
import json
import math
import sys
from pathlib import Path


def num(v):
    return float("nan") if v is None else float(v)


def main(dirs):
    worst, pairs, covered, covered_unc = 0.0, 0, 0, 0
    for d in dirs:
        r = json.loads((Path(d) / "report.json").read_text())
        rough = r["roughness"]
        scales = r["scales_m"]
        print(f"{d}: noise correction {rough.get('noise_correction')}, height noise "
              f"{num(rough.get('height_noise_std_m')) * 1e3:.4f} mm, height RMSE vs truth "
              f"{num(r['profile']['height_rmse_m']) * 1e3:.4f} mm")
        print("  scale  true mm  unc err  corr err  floor mm  ci95 mm         covers  upper  left out")
        rejected = rough.get("corrected_rejected_frames", [0] * len(scales))
        implied = []
        for k, s in enumerate(scales):
            # The paired truth (true_std_m = paired_true_std_m, issue 21): the noise study
            # asks how well sigma is corrected for the rows measured, not for the rows lost.
            t = num(rough["true_std_m"][k])
            u = num(rough["uncorrected_std_m"][k])
            c = num(rough["corrected_std_m"][k])
            fl = num(rough["noise_floor_std_m"][k])
            lo, hi = (num(v) for v in rough["corrected_std_ci95_m"][k])
            ulo, uhi = (num(v) for v in rough["uncorrected_std_ci95_m"][k])
            up = rough["corrected_upper_bound"][k]
            cov = lo <= t <= hi
            print(f"  {s * 1e3:4.0f}  {t * 1e3:8.4f}  {100 * (u / t - 1):+6.1f}%  "
                  f"{100 * (c / t - 1):+6.1f}%  {fl * 1e3:8.4f}  [{lo * 1e3:.4f}, {hi * 1e3:.4f}]"
                  f"  {'yes' if cov else 'NO '}  {'upper' if up else '     '}  {rejected[k]}")
            if s >= 0.0195:
                worst = max(worst, abs(c / t - 1))
                pairs += 1
                covered += cov
                covered_unc += ulo <= t <= uhi
            n = round(s / 0.001)
            if 0.0195 <= s <= 0.0505 and fl > 0:
                # The floor's own n: F = s^2 (n - 2) / n, so s^2 = F n / (n - 2).
                n_ratio = fl * fl / (num(rough["height_noise_std_m"]) ** 2)
                implied.append((u * u - t * t) / n_ratio)
        if implied:
            mean = sum(implied) / len(implied)
            print(f"  noise the truth implies at 20-50 mm: "
                  f"{math.sqrt(max(mean, 0)) * 1e3:.4f} mm")
        # The estimators, from series.csv (mean square over frames).
        import csv
        with open(Path(d) / "series.csv") as f:
            rows = list(csv.DictReader(f))
        for col in ("height_noise_std_m", "height_noise_mad_std_m"):
            vals = [float(x[col]) ** 2 for x in rows if x.get(col)]
            if vals:
                print(f"  {col}: {math.sqrt(sum(vals) / len(vals)) * 1e3:.4f} mm "
                      f"over {len(vals)} frames")
    if pairs:
        print(f"summary: worst |corrected error| at >= 20 mm {100 * worst:.1f} %; corrected "
              f"95 % interval covers the truth in {covered}/{pairs} = {100 * covered / pairs:.0f} %"
              f" of (scale, run) pairs (uncorrected interval: {covered_unc}/{pairs})")


def table_row(name, dirs):
    """One row of the shipped-surface table: height noise range, worst corrected (uncorrected)
    error at >= 20 mm, the 10 mm errors' range, coverage at >= 20 mm, upper bounds."""
    noise, worst, worst_unc, ten, ten_unc, pairs, covered, upper = [], 0.0, 0.0, [], [], 0, 0, 0
    for d in dirs:
        r = json.loads((Path(d) / "report.json").read_text())
        rough = r["roughness"]
        noise.append(num(rough.get("height_noise_std_m")) * 1e3)
        for k, s in enumerate(r["scales_m"]):
            t = num(rough["true_std_m"][k])
            u, c = num(rough["uncorrected_std_m"][k]), num(rough["corrected_std_m"][k])
            lo, hi = (num(v) for v in rough["corrected_std_ci95_m"][k])
            if abs(s - 0.01) < 1e-9:
                ten.append(100 * (c / t - 1))
                ten_unc.append(100 * (u / t - 1))
            if s >= 0.0195:
                worst, worst_unc = max(worst, abs(c / t - 1)), max(worst_unc, abs(u / t - 1))
                pairs += 1
                covered += lo <= t <= hi
                upper += bool(rough["corrected_upper_bound"][k])
    print(f"| {name} | {min(noise):.3f}-{max(noise):.3f} mm | {100 * worst:.1f} % "
          f"({100 * worst_unc:.1f} %) | {min(ten):+.1f}..{max(ten):+.1f} % "
          f"({min(ten_unc):+.1f}..{max(ten_unc):+.1f} %) | {covered} / {pairs} | {upper} |")


def seed_rows(dirs):
    """Per run: | run | 10 mm | 20 mm | 30 mm | 50 mm | 75-180 mm | covered | left out |."""
    def err(c, u, t, up):
        return "upper bound" if up else f"{100 * (c / t - 1):+.1f} % ({100 * (u / t - 1):+.1f} %)"
    for d in dirs:
        r = json.loads((Path(d) / "report.json").read_text())
        rough, scales = r["roughness"], r["scales_m"]
        rejected = rough.get("corrected_rejected_frames", [0] * len(scales))
        cells, big, pairs, covered, out = [], [], 0, 0, []
        for k, s in enumerate(scales):
            t = num(rough["true_std_m"][k])
            u, c = num(rough["uncorrected_std_m"][k]), num(rough["corrected_std_m"][k])
            up = bool(rough["corrected_upper_bound"][k])
            lo, hi = (num(v) for v in rough["corrected_std_ci95_m"][k])
            if s < 0.0745:
                cells.append(err(c, u, t, up))
            else:
                big.append(100 * (c / t - 1))
            out.append(str(rejected[k]))
            if s >= 0.0195:
                pairs += 1
                covered += lo <= t <= hi
        print(f"| {Path(d).name} | " + " | ".join(cells) +
              f" | {min(big):+.1f}..{max(big):+.1f} % | {covered} / {pairs} | {' '.join(out)} |")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--table", metavar="NAME", help="one row of the shipped-surface table")
    mode.add_argument("--seed-rows", action="store_true", help="one row per run (Targets)")
    ap.add_argument("runs", nargs="+", metavar="RUN_DIR", help="run folders (report.json, series.csv)")
    a = ap.parse_args()
    for d in a.runs:
        if not (Path(d) / "report.json").is_file():
            sys.exit(f"noise_study: {Path(d).resolve()}: no report.json (not a run folder)")
    if a.table:
        table_row(a.table, a.runs)
    elif a.seed_rows:
        seed_rows(a.runs)
    else:
        main(a.runs)
