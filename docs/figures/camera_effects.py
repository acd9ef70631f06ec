#!/usr/bin/python3
"""The stripe as each simulated camera effect shows it (docs/simulator.md, "What a real
camera adds"): for every render folder given, a crop of frame 0 around the true stripe
at the middle row and the red level across the line there (five rows averaged).

    camera_effects.py OUT.png LABEL=DIR [LABEL=DIR ...]

Each DIR is the output of `roughscan render ... --frames 1` (frame_000000.png and
stripe_000000.csv, whose col_px is the true stripe column per row).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HALF_WIDTH = 24  # crop half-width (px)
HALF_HEIGHT = 40  # crop half-height (px)


def true_columns(path):
    cols = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            if row["stripe"] == "0" and row["col_px"] not in ("", "nan"):
                cols[int(row["row"])] = float(row["col_px"])
    return cols


def main():
    if len(sys.argv) < 3:
        sys.exit("usage: camera_effects.py OUT.png LABEL=DIR [LABEL=DIR ...]")
    cases = [a.split("=", 1) for a in sys.argv[2:]]
    fig, axes = plt.subplots(2, len(cases), figsize=(2.2 * len(cases), 5.2),
                             gridspec_kw={"height_ratios": [1.6, 1]})
    axes = np.atleast_2d(axes).reshape(2, len(cases))
    for k, (label, folder) in enumerate(cases):
        img = plt.imread(f"{folder}/frame_000000.png")
        if img.dtype != np.uint8:
            img = (img * 255).round().astype(np.uint8)
        cols = true_columns(f"{folder}/stripe_000000.csv")
        v = img.shape[0] // 2
        while v not in cols and v > 0:
            v -= 1
        u = int(round(cols[v]))
        u0, v0 = max(0, u - HALF_WIDTH), max(0, v - HALF_HEIGHT)
        crop = img[v0:v + HALF_HEIGHT, u0:u + HALF_WIDTH, :3]
        axes[0, k].imshow(crop, interpolation="nearest")
        axes[0, k].set_title(label, fontsize=9)
        axes[0, k].axhline(v - v0, color="w", lw=0.5, ls=":")
        axes[0, k].set_xticks([])
        axes[0, k].set_yticks([])
        red = img[v - 2:v + 3, u0:u + HALF_WIDTH, 0].astype(float).mean(axis=0)
        x = np.arange(u0, u0 + red.size) - cols[v]
        axes[1, k].plot(x, red, "r.-", lw=0.8, ms=3)
        axes[1, k].axvline(0, color="k", lw=0.5, ls="--")
        axes[1, k].set_ylim(0, 260)
        axes[1, k].set_xlabel("column - true centre (px)", fontsize=8)
        if k == 0:
            axes[1, k].set_ylabel("red (DN), rows v-2..v+2", fontsize=8)
        axes[1, k].tick_params(labelsize=7)
    fig.suptitle("The laser stripe through the simulated camera: crop (top), red across "
                 "the line at the marked row (bottom)", fontsize=9)
    fig.tight_layout()
    fig.savefig(sys.argv[1], dpi=130)


if __name__ == "__main__":
    main()
