#!/usr/bin/env python3
"""The multi-lag floor on dumped profiles (docs/roughness.md, "The multi-lag floor").

For each .npz of scripts/noise_profiles_dump.py prints, pooled over its profiles, at the
scale given (20 mm by default), in units of the three-point s^2 (Q(1)):
  - the floor the truth implies: mean over frames of V(z) - V(h) (docs/design.md §5 variance
    of the measured and of the true profile at the same samples);
  - the errors' own floor: mean V(z - h);
  - the three-point floor (n - 2) / n;
  - the multi-lag fit of core/measure/noise_floor.hpp on the pooled chords (lags 1-6,
    c_0..c_3 and A L^3) and its misfit at lag 8 (the check: full weight at |misfit| <= 0.075,
    none from 0.125).

    PYTHONPATH=build/python /usr/bin/python3 scripts/noise_floor_fit_study.py out/prof_*.npz [--scale-m 0.02]
"""
import argparse

import numpy as np

import roughscan

LAGS, FIT_LAGS, CORR_LAGS = 8, 6, 3


def chord_squares(x, z, lag):
    """Squared normalised lag-L chord residuals (NaN-free, x strictly ordered)."""
    n = len(z)
    x0, x1, x2 = x[:n - 2 * lag], x[lag:n - lag], x[2 * lag:]
    z0, z1, z2 = z[:n - 2 * lag], z[lag:n - lag], z[2 * lag:]
    with np.errstate(invalid="ignore", divide="ignore"):
        a = (x2 - x1) / (x2 - x0)
        b = (x1 - x0) / (x2 - x0)
        d2 = (z1 - a * z0 - b * z2) ** 2 / (1 + a * a + b * b)
    return d2[np.isfinite(d2) & (a > 0) & (b > 0)]


def model_row(lag):
    row = np.zeros(CORR_LAGS + 2)
    row[0] = 1.0
    if lag <= CORR_LAGS:
        row[lag] -= 4.0 / 3.0
    if 2 * lag <= CORR_LAGS:
        row[2 * lag] += 1.0 / 3.0
    row[-1] = lag ** 3
    return row


def floor_factor(c, n):
    """(c_0 (n - 2) + sum_k c_k tau_k(n)) / n on a uniform grid."""
    u = np.arange(n) - (n - 1) / 2.0
    sxx = n * (n * n - 1) / 12.0
    total = c[0] * (n - 2)
    for k in range(1, CORR_LAGS + 1):
        total += c[k] * -2.0 * ((n - k) / n + np.sum(u[:n - k] * u[k:]) / sxx)
    return total / n


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("npz", nargs="+")
    ap.add_argument("--scale-m", type=float, default=0.02)
    args = ap.parse_args()
    mv = roughscan.MultiscaleVariance([args.scale_m], "ls")
    print("file: implied / errors' own / three-point / multi-lag fit (misfit at lag 8)")
    for path in args.npz:
        data = np.load(path)
        sums, counts = np.zeros(LAGS), np.zeros(LAGS)
        vz, vh, ve, dx = [], [], [], []
        for i in range(int(data["frames"])):
            x, z, h = data[f"x_{i}"], data[f"z_{i}"], data[f"h_{i}"]
            for lag in range(1, LAGS + 1):
                d2 = chord_squares(x, z, lag)
                sums[lag - 1] += d2.sum()
                counts[lag - 1] += len(d2)
            ok = np.isfinite(z - h) & np.isfinite(x)
            if ok.sum() < 50:
                continue
            dx.append(np.nanmedian(np.abs(np.diff(x))))
            vz.append(mv.compute(x, z)["variance_m2"][0])
            vh.append(mv.compute(x, np.where(ok, h, np.nan))["variance_m2"][0])
            ve.append(mv.compute(x, np.where(ok, z - h, np.nan))["variance_m2"][0])
        q = sums / counts
        q1 = q[0]
        q = q / q1
        design = np.array([model_row(lag) for lag in range(1, FIT_LAGS + 1)])
        c = np.linalg.lstsq(design, q[:FIT_LAGS], rcond=None)[0]
        misfit = (q[-1] - model_row(LAGS) @ c) / q[-1]
        n = int(round(args.scale_m / np.median(dx)))
        print(f"{path} (n {n}): {(np.nanmean(vz) - np.nanmean(vh)) / q1:.3f} / "
              f"{np.nanmean(ve) / q1:.3f} / {(n - 2) / n:.3f} / {floor_factor(c, n):.3f} "
              f"({misfit:+.3f})")


if __name__ == "__main__":
    main()
