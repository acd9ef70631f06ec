#!/usr/bin/env python3
"""What the stripe picks row by row against the simulator's truth (docs/templates.md, "Low
sun: grass measured on its least hidden stretches"): one single-class run of
scenarios/templates.yaml through roughscan.Simulator and roughscan.Pipeline, and per row of
every measured frame (after the first five) whether the true line is lit and seen
(truth `stripes[0]`), whether the pipeline kept a centre, and whether that centre is within
2 px of the true column. Prints the fractions of rows and the run lengths of rows with a
centre. The laser power is fixed (the exposure loop of `roughscan run` is not in this path:
pass the power the loop settles at, report.json `exposure.laser_power_mw`).

    PYTHONPATH=build/python /usr/bin/python3 scripts/stripe_rows_truth.py \\
        --surface grass --seed 800001 --laser-mw 25 [--low-sun]
"""
import argparse
import pathlib

import numpy as np

import roughscan

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--surface", required=True)
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--laser-mw", type=float, required=True)
    ap.add_argument("--low-sun", action="store_true", help="600 W/m2 at 20 deg elevation")
    ap.add_argument("--tolerance-px", type=float, default=2.0)
    args = ap.parse_args()
    overrides = {"seed": args.seed, "terrain.base.type": args.surface,
                 "sensor.laser.power_mw": args.laser_mw}
    if args.low_sun:
        overrides.update({"lighting.sun.irradiance_w_m2": 600, "lighting.sun.elevation_deg": 20})
    scenario = roughscan.Scenario.load(ROOT / "scenarios" / "templates.yaml", overrides)
    sim, pipeline = roughscan.Simulator(scenario), roughscan.Pipeline(scenario)
    counts = dict(rows=0, seen=0, centre=0, on_line=0, off_line=0)
    runs = []
    measured = 0
    while (frame := sim.capture()) is not None:
        result = pipeline.step(frame)
        if not result.has_measurement or not result.profiles:
            continue
        measured += 1
        if measured <= 5:
            continue
        p, s = result.profiles[0], frame.truth["stripes"][0]
        rows = np.asarray(p.row)
        col = np.asarray(p.col_px, float)
        true_col = np.asarray(s["col_px"], float)[rows]
        seen = np.asarray(s["lit"])[rows] & np.asarray(s["visible"])[rows]
        centre = np.isfinite(col)
        on = centre & np.isfinite(true_col) & (np.abs(col - true_col) <= args.tolerance_px)
        counts["rows"] += len(col)
        counts["seen"] += int(seen.sum())
        counts["centre"] += int(centre.sum())
        counts["on_line"] += int(on.sum())
        counts["off_line"] += int((centre & ~on).sum())
        edges = np.diff(np.r_[0, centre.astype(int), 0])
        runs += list(np.where(edges == -1)[0] - np.where(edges == 1)[0])
    runs = np.asarray(runs)
    n = max(counts["rows"], 1)
    print(f"{args.surface}, seed {args.seed}, {'low sun' if args.low_sun else 'shade'}, "
          f"{args.laser_mw} mW: {measured} measured frames")
    for k in ("seen", "centre", "on_line", "off_line"):
        print(f"  rows {k}: {counts[k] / n:.3f}")
    if len(runs):
        print(f"  runs of rows with a centre: median {np.median(runs):.0f} rows, "
              f"{runs[runs >= 10].sum() / runs.sum():.2f} of those rows in runs >= 10")


if __name__ == "__main__":
    main()
