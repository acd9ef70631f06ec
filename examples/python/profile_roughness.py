#!/usr/bin/env python3
"""The multiscale roughness of one profile, with a plot: std of the detrended height per
window width, least squares against a robust detrender.

  PYTHONPATH=build/python /usr/bin/python3 examples/python/profile_roughness.py [PROFILE.csv] [--out roughness.png]

PROFILE.csv has columns x_m,z_m (as `roughscan analyze` reads); without one, a seeded
fractal profile (Hurst 0.7, 2 m at 1 mm) with a few spikes is made here.
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import roughscan

SCALES_M = [0.01, 0.02, 0.03, 0.05, 0.075, 0.1, 0.14, 0.18]


def synthetic_profile(n=2000, dx_m=1e-3, hurst=0.7, seed=1):
    """Spectral synthesis of a fractal profile (PSD ~ f^-(1 + 2H)), 5 mm RMS, plus spikes."""
    rng = np.random.default_rng(seed)
    f = np.fft.rfftfreq(n, dx_m)
    amplitude = np.zeros_like(f)
    amplitude[1:] = f[1:] ** (-(0.5 + hurst))
    z = np.fft.irfft(amplitude * np.exp(2j * np.pi * rng.random(f.size)), n)
    z *= 0.005 / z.std()
    z[rng.choice(n, 3, replace=False)] += 0.01  # occluded rows, as a stripe would give
    return np.arange(n) * dx_m, z


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("profile", nargs="?", help="CSV with x_m,z_m columns")
    ap.add_argument("--out", default="roughness.png")
    args = ap.parse_args()
    if args.profile:
        data = np.genfromtxt(args.profile, delimiter=",", names=True)
        x, z = data["x_m"], data["z_m"]
    else:
        x, z = synthetic_profile()

    fig, ax = plt.subplots(figsize=(5, 3.5))
    for detrend in ("ls", "huber"):
        r = roughscan.analyze(x, z, scales_m=SCALES_M, detrend=detrend)
        std_mm = [s * 1e3 if s is not None else np.nan for s in r["std_m"]]
        print(detrend, " ".join(f"{w * 1e3:.0f}mm:{s:.2f}" for w, s in zip(r["scales_m"], std_mm)))
        ax.loglog(np.array(r["scales_m"]) * 1e3, std_mm, "o-", label=detrend)
    ax.set_xlabel("window width (mm)")
    ax.set_ylabel("detrended height std (mm)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
