#!/usr/bin/env python3
"""How far the frames of a run stand out at each scale, in the units of the outlier-frame rule
(core/measure/noise_floor.hpp, kOutlierFrameRobustSigmas; docs/roughness.md, "Pooling the
frames"). Per run and scale, with y_f = ln v_f, v_f = est_std_<s>^2 of series.csv over the
measured frames, prints the largest excess of a frame over the medians of the 5 frames before
and of the 5 after (the smaller of the two) in units of 1.4826 MAD of y_f - median of its 10
neighbours (the rule), and in parentheses the largest (y_f - median y) / (1.4826 MAD y) over
the whole run and over every window of the last K frames (--window, the running average's).

    /usr/bin/python3 scripts/frame_outlier_study.py out/noise_coarse_s11 out/noise_coarse_s12 ...
"""
import argparse
import pathlib

import numpy as np
import pandas as pd


K = 5  # frames on each side (kOutlierFrameNeighbours)
MIN_SIDE = 3  # a side with fewer frames is not used


def isolated_z(v):
    """The rule's z per frame: ln v_f above the median of the K frames before and above the
    median of the K frames after (each side with at least MIN_SIDE frames; the smaller
    excess of the usable sides), over 1.4826 MAD of the frames' excess over their
    neighbours' median (the K before and K after pooled)."""
    ok = v > 0
    y = np.log(v[ok])
    n = len(y)
    if n < 40:
        return np.full(len(v), np.nan)
    resid, excess = np.empty(n), np.empty(n)
    for i in range(n):
        before, after = y[max(0, i - K):i], y[i + 1:i + 1 + K]
        resid[i] = y[i] - np.median(np.concatenate([before, after]))
        sides = [np.median(b) for b in (before, after) if len(b) >= MIN_SIDE]
        excess[i] = min(y[i] - m for m in sides)
    mad = np.median(np.abs(resid - np.median(resid)))
    z = np.full(len(v), np.nan)
    if mad > 0:
        z[ok] = excess / (1.482602218505602 * mad)
    return z


def robust_z(v):
    y = np.log(v[v > 0])
    if len(y) < 8:
        return np.full(len(v), np.nan)
    med = np.median(y)
    mad = np.median(np.abs(y - med))
    if mad <= 0:
        return np.full(len(v), np.nan)
    return (np.log(np.where(v > 0, v, np.nan)) - med) / (1.482602218505602 * mad)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--window", type=int, default=20)
    args = ap.parse_args()
    worst_run = worst_window = -np.inf
    for run in args.runs:
        d = pd.read_csv(pathlib.Path(run) / "series.csv")
        d = d[d["measured"] == 1]
        cols = [c for c in d.columns if c.startswith("est_std_") and c.endswith("mm")]
        parts = []
        for c in cols:
            v = d[c].to_numpy(float) ** 2
            v = v[np.isfinite(v)]
            z = robust_z(v)
            zr = np.nanmax(z) if np.isfinite(z).any() else np.nan
            zi = isolated_z(v)
            zi = np.nanmax(zi) if np.isfinite(zi).any() else np.nan
            zw = -np.inf
            for end in range(8, len(v) + 1):
                w = robust_z(v[max(0, end - args.window):end])
                if np.isfinite(w).any():
                    zw = max(zw, np.nanmax(w))
            parts.append(f"{c[8:]} {zi:5.1f} ({zr:4.1f}/{zw:4.1f})")
            if np.isfinite(zi):
                worst_run = max(worst_run, zi)
            worst_window = max(worst_window, zw)
        print(f"{run}: largest z of the rule (global ln v over the run / over windows of K): "
              + ", ".join(parts))
    print(f"largest z over these runs: rule {worst_run:.1f}, window {worst_window:.1f}")


if __name__ == "__main__":
    main()
