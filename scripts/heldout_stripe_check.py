#!/usr/bin/python3
"""Emulates the held-out check of roughscan issue 15 with the simulator's webcam camera.

The issue measured `roughscan stripe` on real laser-on/laser-off photographs of a flat
chessboard and a curved plaster bust (not in the repository). This script makes the same kind
of pairs with scenarios/webcam.yaml's camera (1280 x 960, Bayer, speckle, blooming, MJPEG, a
saturating stripe: the exposure loop is off and the exposure fixed) and scores every
extraction the same way:
  flat    a plane (a zero heightmap): RMS residual of the centres to a straight line
          (least squares col = p + q row over the rows with a centre);
  curved  a smooth ridge with sinusoidal relief (by default a 50 mm ridge of Gaussian width 20 mm):
          % of rows whose centre is within 1.5 px of (a) a plain 9-px centre of gravity of
          (on - off) red around the row's maximum, as the issue's reference, and (b) the
          simulator's true stripe column (stripe_000000.csv); rows without a centre count
          as misses, rows where the truth has no lit, visible stripe are left out.
Each target is rendered at `--frames` poses (laser on, then the same poses with
sensor.laser.power_mw=0: the laser-off image), so the table pools frames x 960 rows.

  /usr/bin/python3 scripts/heldout_stripe_check.py --roughscan build/app/roughscan \
      --out /tmp/heldout [--frames 2] [--seed 1] [--ridge-mm 50 --ridge-width-mm 20]
      [--laser-mw 15] [--reuse] [--set sensor.camera.pixel_format=yuyv]

prints a Markdown table (docs/roughness.md, "The held-out check, emulated"). Run it from the
repository root (the scenario path is relative).
"""

import argparse
import csv
import os
import subprocess
import sys

import numpy as np
from PIL import Image

EXTRACTIONS = ["max", "parabola", "gaussian", "centroid", "flanks", "cog", "steger"]

# Fixed settings of the pairs: the stripe saturates (exposure loop off, exposure fixed).
COMMON = [
    "sensor.camera.exposure_control.enabled=false",
    "sensor.camera.exposure_s=0.005",
    "terrain.base.cell_m=0.002",
    "terrain.base.height_scale=1",
    "platform.speed_m_s=0.05",
]


def write_pfm(path, z):
    """Single-channel little-endian PFM (bottom row first, as the format says)."""
    with open(path, "wb") as f:
        f.write(b"Pf\n%d %d\n-1.0\n" % (z.shape[1], z.shape[0]))
        f.write(np.ascontiguousarray(z[::-1], dtype="<f4").tobytes())


def heightmaps(out, ridge_m, ridge_width_m):
    """A plane and a curved surface (x along travel, y across; 2 mm cells, 1.6 x 1.0 m)."""
    nx, ny = 800, 500
    y = (np.arange(ny) - ny / 2) * 0.002
    flat = np.zeros((ny, nx), np.float32)
    # A ridge along the travel (a bust's cheek-to-nose curve) plus gentle sinusoids.
    ridge = ridge_m * np.exp(-0.5 * (y / ridge_width_m) ** 2) + 0.008 * np.sin(2 * np.pi * y / 0.11)
    curved = np.repeat(ridge[:, None], nx, axis=1).astype(np.float32)
    paths = {}
    for name, z in (("flat", flat), ("curved", curved)):
        paths[name] = os.path.join(out, name + ".pfm")
        write_pfm(paths[name], z)
    return paths


def render(args, target, heightmap, laser_on):
    folder = os.path.join(args.out, "%s_%s" % (target, "on" if laser_on else "off"))
    if args.reuse and os.path.exists(os.path.join(folder, "poses.json")):
        return folder
    cmd = [args.roughscan, "render", "scenarios/webcam.yaml", "--out", folder,
           "--frames", str(args.frames), "--seed", str(args.seed),
           "--set", "terrain.base.type=heightmap",
           "--set", "terrain.base.file=" + os.path.abspath(heightmap)]
    for s in COMMON + args.set:
        cmd += ["--set", s]
    cmd += ["--set", "sensor.laser.power_mw=%g" % (args.laser_mw if laser_on else 0.0)]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return folder


def red(path):
    return np.asarray(Image.open(path).convert("RGB"), dtype=np.float64)[:, :, 0]


def centres(args, on, off, extraction):
    out = subprocess.run([args.roughscan, "stripe", on, "--background", off,
                          "--extraction", extraction], check=True, capture_output=True,
                         text=True).stdout.splitlines()
    col = np.full(len(out) - 1, np.nan)
    for line in out[1:]:
        row, c, _ = line.split(",")
        if c:
            col[int(row)] = float(c)
    return col


def cog9(on, off):
    """The issue's reference: a 9-px centre of gravity of (on - off) red around each row's max."""
    d = np.maximum(0.0, red(on) - red(off))
    ref = np.full(d.shape[0], np.nan)
    for r in range(d.shape[0]):
        p = int(np.argmax(d[r]))
        if d[r, p] <= 0:
            continue
        a, b = max(0, p - 4), min(d.shape[1], p + 5)
        w = d[r, a:b]
        ref[r] = np.sum(np.arange(a, b) * w) / np.sum(w)
    return ref


def truth(folder, frame, rows):
    col = np.full(rows, np.nan)
    with open(os.path.join(folder, "stripe_%06d.csv" % frame)) as f:
        for rec in csv.DictReader(f):
            if rec["stripe"] == "0" and rec["lit"] == "1" and rec["visible"] == "1" and rec["col_px"]:
                col[int(rec["row"])] = float(rec["col_px"])
    return col


def line_residual(col):
    r = np.nonzero(np.isfinite(col))[0]
    q, p = np.polyfit(r, col[r], 1)
    return float(np.sqrt(np.mean((col[r] - p - q * r) ** 2))), len(r)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--roughscan", default="build/app/roughscan")
    ap.add_argument("--out", default="/tmp/heldout_stripe_check")
    ap.add_argument("--frames", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--extractions", default=",".join(EXTRACTIONS))
    ap.add_argument("--ridge-mm", type=float, default=50.0, help="height of the curved target's ridge")
    ap.add_argument("--ridge-width-mm", type=float, default=20.0, help="its Gaussian width")
    ap.add_argument("--laser-mw", type=float, default=15.0,
                    help="laser power (the scenario's 15 mW just clips the line's core; 60 mW "
                         "flat-tops it over several pixels)")
    ap.add_argument("--reuse", action="store_true", help="keep pairs already rendered in --out")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a further scenario key for the renders, e.g. "
                         "sensor.camera.pixel_format=yuyv (repeatable)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    maps = heightmaps(args.out, args.ridge_mm / 1000, args.ridge_width_mm / 1000)
    kinds = args.extractions.split(",")
    folders = {(t, on): render(args, t, maps[t], on) for t in maps for on in (True, False)}
    pair = lambda t, k: (os.path.join(folders[(t, True)], "frame_%06d.png" % k),
                         os.path.join(folders[(t, False)], "frame_%06d.png" % k))
    # Saturation and the line's slope, to show what the pairs are.
    on0, off0 = pair("curved", 0)
    tcol = truth(folders[("curved", True)], 0, red(on0).shape[0])
    slope = float(np.nanmax(np.abs(np.diff(tcol))))
    sat_rows = float(np.mean(np.sum(red(on0) >= 254.5, axis=1)))
    print("pairs: %d frames per target, seed %d, laser %g mW; curved target: steepest stripe "
          "slope %.2f px/row; %.2f laser-on red pixels per row at 255" % (
              args.frames, args.seed, args.laser_mw, slope, sat_rows))
    print()
    print("| extraction | flat: RMS residual to a line (px) | curved: rows within 1.5 px of "
          "the 9-px CoG | curved: rows within 1.5 px of the true column |")
    print("| --- | --- | --- | --- |")
    rows_ref = []
    for kind in kinds + ["(9-px CoG reference)"]:
        sq, n_flat, ok_ref, ok_true, n_ref, n_true = 0.0, 0, 0, 0, 0, 0
        for k in range(args.frames):
            on, off = pair("flat", k)
            col = cog9(on, off) if kind.startswith("(") else centres(args, on, off, kind)
            res, n = line_residual(col)
            sq += res * res * n
            n_flat += n
            on, off = pair("curved", k)
            col = cog9(on, off) if kind.startswith("(") else centres(args, on, off, kind)
            ref = cog9(on, off)
            tru = truth(folders[("curved", True)], k, len(col))
            m = np.isfinite(ref)
            ok_ref += int(np.sum(np.abs(col[m] - ref[m]) <= 1.5))
            n_ref += int(np.sum(m))
            m = np.isfinite(tru)
            ok_true += int(np.sum(np.abs(col[m] - tru[m]) <= 1.5))
            n_true += int(np.sum(m))
        print("| %s | %.2f | %.1f %% | %.1f %% |" % (kind, np.sqrt(sq / n_flat),
                                                   100.0 * ok_ref / n_ref,
                                                   100.0 * ok_true / n_true))
        sys.stdout.flush()


if __name__ == "__main__":
    main()
