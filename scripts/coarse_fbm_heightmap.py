#!/usr/bin/env python3
"""Writes a coarse fractal heightmap (PFM, one float per 1 cm cell by default) for the
`heightmap` terrain: ground-like relief whose fine scales are smooth, so that at 20-30 mm the
true roughness is close to the measurement's height noise (docs/roughness.md, "Noise floor").

The field is spectral fBm, PSD ~ f^-(2H+2), on an nx x ny grid, mean removed and scaled to
the requested standard deviation; the simulator samples it bilinearly onto its 1 mm grid, so
between cell centres the ground is a bilinear patch. Same seed -> same file.

    /usr/bin/python3 scripts/coarse_fbm_heightmap.py --seed 1 --std-m 0.02 out/coarse_s1.pfm
"""
import argparse
import os
import sys

import numpy as np


def coarse_fbm(nx, ny, hurst, std_m, seed):
    rng = np.random.default_rng(seed)
    fx = np.fft.fftfreq(nx)[None, :]
    fy = np.fft.fftfreq(ny)[:, None]
    f = np.hypot(fx, fy)
    f[0, 0] = 1.0
    amplitude = f ** (-(hurst + 1.0))  # sqrt of PSD f^-(2H+2)
    amplitude[0, 0] = 0.0
    phase = rng.standard_normal((ny, nx)) + 1j * rng.standard_normal((ny, nx))
    z = np.real(np.fft.ifft2(amplitude * phase))
    z -= z.mean()
    return (z * (std_m / z.std())).astype(np.float32)


def write_pfm(path, z):
    ny, nx = z.shape
    folder = os.path.dirname(path)
    if folder:
        os.makedirs(folder, exist_ok=True)
    with open(path, "wb") as out:
        out.write(b"Pf\n%d %d\n-1.0\n" % (nx, ny))
        # PFM stores the bottom row first, little-endian (scale -1).
        out.write(np.ascontiguousarray(z[::-1]).astype("<f4").tobytes())


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out", help="PFM file to write")
    p.add_argument("--seed", type=int, required=True)
    p.add_argument("--std-m", type=float, default=0.02, help="relief standard deviation (m)")
    p.add_argument("--hurst", type=float, default=0.8)
    p.add_argument("--nx", type=int, default=220, help="cells along x (travel)")
    p.add_argument("--ny", type=int, default=120, help="cells along y (lateral)")
    a = p.parse_args()
    if a.std_m <= 0 or not 0 < a.hurst < 1 or a.nx < 2 or a.ny < 2:
        sys.exit("coarse_fbm_heightmap: need std-m > 0, 0 < hurst < 1, nx and ny >= 2")
    try:
        write_pfm(a.out, coarse_fbm(a.nx, a.ny, a.hurst, a.std_m, a.seed))
    except OSError as e:
        sys.exit(f"coarse_fbm_heightmap: cannot write {a.out}: {e.strerror}")


if __name__ == "__main__":
    main()
