#!/usr/bin/env python3
"""Why the three-point floor reads low on coarse relief: the height errors of neighbouring
rows against the simulator's truth (docs/roughness.md, "How the floor is measured").

Simulates FRAMES frames of the quickstart head over a coarse fBm heightmap
(scripts/coarse_fbm_heightmap.py) per seed, and per measured profile takes the height
error e_j = z_j - h(x_j) (h: the true surface at the measured lateral positions). Prints,
pooled over the frames of a seed:
  - the lag-k autocorrelation rho_k of e (after removing each frame's error mean and
    slope), k = 1..4;
  - s^2 = mean e^2 after that detrending, the three-point estimate of s^2 from the measured
    profile (what the run uses), from the errors alone, and what the three-point estimator
    reads on noise with these rho: s^2 (1 - 4 rho_1 / 3 + rho_2 / 3) (uniform spacing);
  - the floor the errors really put under each scale, the mean window variance of e
    (docs/design.md §5), against s^2 (n - 2) / n and against the three-point floor.
Development seeds only (11-13 by default).

    PYTHONPATH=build/python /usr/bin/python3 scripts/noise_error_correlation.py [--seeds 11,12,13] [--frames 30]
"""
import argparse
import os
import pathlib
import subprocess
import sys
import tempfile

import numpy as np

import roughscan

ROOT = pathlib.Path(__file__).resolve().parents[1]


def three_point(x, z):
    """Mean square of the normalised three-point residuals (core/measure/noise_floor.hpp)."""
    ok = np.isfinite(x) & np.isfinite(z)
    x0, x1, x2 = x[:-2], x[1:-1], x[2:]
    z0, z1, z2 = z[:-2], z[1:-1], z[2:]
    good = ok[:-2] & ok[1:-1] & ok[2:] & (x2 != x0)
    span = np.where(good, x2 - x0, 1.0)
    a, b = (x2 - x1) / span, (x1 - x0) / span
    good &= (a > 0) & (b > 0)
    e = (z1 - a * z0 - b * z2) / np.sqrt(1 + a * a + b * b)
    return e[good]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", default="11,12,13")
    ap.add_argument("--frames", type=int, default=30)
    args = ap.parse_args()
    scales = [0.01, 0.02, 0.03, 0.05]
    mv = roughscan.MultiscaleVariance(scales, "ls")
    with tempfile.TemporaryDirectory() as tmp:
        for seed in (int(s) for s in args.seeds.split(",")):
            pfm = os.path.join(tmp, f"coarse_s{seed}.pfm")
            subprocess.run([sys.executable, str(ROOT / "scripts" / "coarse_fbm_heightmap.py"),
                            "--seed", str(seed), "--std-m", "0.02", pfm], check=True)
            scenario = roughscan.Scenario.load(ROOT / "scenarios" / "quickstart.yaml", {
                "terrain.base.type": "heightmap", "terrain.base.file": pfm,
                "terrain.base.cell_m": 0.01, "seed": seed, "frames": args.frames})
            sim = roughscan.Simulator(scenario)
            pipeline = roughscan.Pipeline(scenario)
            lags = 4
            num = np.zeros(lags + 1)
            den = np.zeros(lags + 1)
            tp_meas, tp_err = [], []
            v_err, v_meas, v_true = [], [], []
            for _ in range(args.frames):
                frame = sim.capture()
                if frame is None:
                    break
                result = pipeline.step(frame)
                if not result.has_measurement or not result.profiles:
                    continue
                p = result.profiles[0]
                x, z = np.asarray(p.lateral_m), np.asarray(p.height_m)
                ok = np.isfinite(x) & np.isfinite(z)
                if ok.sum() < 50:
                    continue
                h = np.full_like(z, np.nan)
                h[ok] = sim.true_profile(0, x[ok])
                e = z - h
                ok &= np.isfinite(e)
                # Errors about their own line (the detrending removes a frame's bias).
                coef = np.polyfit(x[ok], e[ok], 1)
                r = np.where(ok, e - np.polyval(coef, x), np.nan)
                for k in range(lags + 1):
                    a, b = r[: len(r) - k], r[k:]
                    both = np.isfinite(a) & np.isfinite(b)
                    num[k] += np.sum(a[both] * b[both])
                    den[k] += both.sum()
                tp_meas.append(three_point(x, z))
                tp_err.append(three_point(x, e))
                v_err.append(mv.compute(x, np.where(ok, e, np.nan))["variance_m2"])
                v_meas.append(mv.compute(x, z)["variance_m2"])
                v_true.append(mv.compute(x, np.where(ok, h, np.nan))["variance_m2"])
            cov = num / den
            rho = cov / cov[0]
            s2 = cov[0]
            tpm = np.mean(np.concatenate(tp_meas) ** 2)
            tpe = np.mean(np.concatenate(tp_err) ** 2)
            pred = s2 * (1 - 4 * rho[1] / 3 + rho[2] / 3)
            print(f"seed {seed} (development), {len(v_err)} profiles:")
            print("  error autocorrelation rho_1..4: " + " ".join(f"{v:+.3f}" for v in rho[1:]))
            print(f"  error RMS s {np.sqrt(s2) * 1e3:.4f} mm; three-point on the profile "
                  f"{np.sqrt(tpm) * 1e3:.4f} mm, on the errors {np.sqrt(tpe) * 1e3:.4f} mm, "
                  f"predicted from rho {np.sqrt(pred) * 1e3:.4f} mm")
            dx = np.nanmedian(np.abs(np.diff(x)))
            ve, vm, vt = (np.nanmean(np.array(v), axis=0) for v in (v_err, v_meas, v_true))
            for k, w in enumerate(scales):
                n = round(w / dx)
                print(f"  {w * 1e3:4.0f} mm (n {n}): errors' own variance {np.sqrt(ve[k]) * 1e3:.4f} mm"
                      f", measured - true {np.sqrt(max(vm[k] - vt[k], 0)) * 1e3:.4f} mm, "
                      f"s^2 (n-2)/n {np.sqrt(s2 * (n - 2) / n) * 1e3:.4f} mm, three-point floor "
                      f"{np.sqrt(tpm * (n - 2) / n) * 1e3:.4f} mm")


if __name__ == "__main__":
    main()
