#!/usr/bin/env python3
"""Simulate 50 frames of gravel and compare your own stripe extractor with the built-in
ones against the simulator's truth: the column error per row and the roughness each
extractor's profiles give (multiscale std at 20 mm) against the true profile's.

  PYTHONPATH=build/python /usr/bin/python3 examples/python/gravel_extractors.py [--frames 50]
      [--terrain-size-m LENGTH,WIDTH]

Every extractor reads the same difference images (the pipeline's own, debug_view=True);
the rest of the chain (triangulation, multiscale variance) is the pipeline's, called stage
by stage. Replace `my_extractor` with yours.
"""
import argparse
import pathlib

import numpy as np

import roughscan

BUILT_IN = ["max", "parabola", "gaussian", "centroid", "flanks", "cog", "steger"]


def my_extractor(difference, col_offset):
    """A threshold centroid: the intensity-weighted mean column of the pixels above half of
    each row's maximum (NaN for an empty row). `difference` is uint16 8.8 fixed point."""
    d = difference.astype(np.float64)
    peak = d.max(axis=1, keepdims=True)
    w = np.where((d >= 0.5 * peak) & (peak > 0), d, 0.0)
    total = w.sum(axis=1)
    cols = np.arange(d.shape[1]) + col_offset
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0, (w * cols).sum(axis=1) / total, np.nan)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=50)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--terrain-size-m", default="",
                    help="LENGTH,WIDTH of the ground (default: the quickstart's)")
    args = ap.parse_args()
    root = pathlib.Path(__file__).resolve().parents[2]
    overrides = {"terrain.base.type": "gravel", "frames": args.frames, "seed": args.seed}
    if args.terrain_size_m:
        overrides["terrain.size_m"] = [float(v) for v in args.terrain_size_m.split(",")]
    scenario = roughscan.Scenario.load(root / "scenarios" / "quickstart.yaml", overrides)
    sim = roughscan.Simulator(scenario)
    pipeline = roughscan.Pipeline(scenario, debug_view=True)
    scale = pipeline.scales_m.index(0.02)
    x0, y0, w, h = pipeline.stripe_windows[0]
    rows = np.arange(y0, y0 + h)

    errors = {k: [] for k in BUILT_IN + ["mine"]}
    variances = {k: [] for k in BUILT_IN + ["mine", "truth"]}
    for _ in range(args.frames):
        frame = sim.capture()
        result = pipeline.step(frame)
        if not result.has_measurement:
            continue
        truth = frame.truth["stripes"][0]
        diff = result.difference[0]
        # Rows below confidence 0.6 dropped, as scenarios/quickstart.yaml does.
        columns = {k: roughscan.extract_stripe_rows(diff, x0, extraction=k, reject_weak_rows=True,
                                                    weak_row_confidence=0.6)[0] for k in BUILT_IN}
        columns["mine"] = my_extractor(diff, x0)
        visible = truth["visible"][rows]
        for name, col in columns.items():
            errors[name].append(np.abs(col - truth["col_px"][rows])[visible & np.isfinite(col)])
            lateral, height = pipeline.triangulate(0, rows, col)
            variances[name].append(pipeline.variance(lateral, height)[scale])
        variances["truth"].append(pipeline.variance(truth["lateral_m"][rows], truth["height_m"][rows])[scale])

    true_std = np.sqrt(np.nanmean(variances["truth"]))
    print(f"gravel, {args.frames} frames, seed {args.seed}: true std at 20 mm {true_std * 1e3:.2f} mm")
    print(f"{'extractor':>10} {'median |col err| px':>20} {'std 20 mm (mm)':>15} {'rel. error':>11}")
    for name in BUILT_IN + ["mine"]:
        err = np.median(np.concatenate(errors[name]))
        std = np.sqrt(np.nanmean(variances[name]))
        print(f"{name:>10} {err:>20.3f} {std * 1e3:>15.2f} {std / true_std - 1:>+10.1%}")


if __name__ == "__main__":
    main()
