#!/usr/bin/python3
"""The occlusion-bias table and figure (docs/roughness.md, "Occlusion bias").

    /usr/bin/python3 scripts/occlusion_study.py DIR [DIR...] [--figure PNG] [--scales 20,50,100,180]

Reads DIR/sweep.csv of `roughscan sweep scenarios/sweeps/occlusion_bias.yaml` or
`occlusion_head.yaml` (or of any sweep whose rows have terrain.base.type and
sensor.laser.ahead_m, optionally sensor.camera.height_m, or of several run folders holding
report.json) and prints, per surface class, camera height and laser distance, averaged over
the seeds (min..max over the seeds in brackets where they differ by more than 1 point):
  - the view angle of the plane below horizontal, atan(camera height / laser distance);
  - hidden: profile.hidden_fraction, the share of the stripe's rows whose lit point the
    camera cannot see; missing: profile.missing_fraction, the share with no height
    (hidden, unlit, not found or rejected as weak);
  - per scale, the error of the estimate against the ground truth
    (roughness.relative_error) and against the truth at the measured positions
    (roughness.paired_relative_error);
then writes a figure: error against the ground truth at each scale vs the hidden fraction
(--x missing: the missing fraction), one marker per class, filled by view angle.

With --fit CLASS[,CLASS...] it also fits the occlusion gain g of
processing.occlusion_gain (core/measure/occlusion_correction.hpp) on those classes' runs
(sweeps run with the gain off): per run and scale >= 20 mm, a = est / ground = 1 +
roughness.relative_error and f = roughness.occlusion_missing_fraction; least squares of
a (1 + g f) - 1 gives g = sum a f (1 - a) / sum (a f)^2; it prints g and the worst error
per run before and after.
"""

import argparse
import csv
import json
import math
import os
import sys
from collections import OrderedDict


def number(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return math.nan
    return v


def rows_of(path):
    """One dict per run: from sweep.csv, or from a run folder's report.json."""
    csv_path = os.path.join(path, "sweep.csv")
    if os.path.exists(csv_path):
        with open(csv_path, newline="") as f:
            return list(csv.DictReader(f))
    with open(os.path.join(path, "report.json")) as f:
        report = json.load(f)
    row = {"terrain.base.type": report["config"]["terrain"]["base"]["type"],
           "sensor.laser.ahead_m": str(report["config"]["sensor"]["laser"]["ahead_m"]),
           "sensor.camera.height_m":
               str(report["config"]["sensor"]["camera"].get("height_m", 0.27)),
           "seed": str(report["seed"]),
           "profile.hidden_fraction": report["profile"]["hidden_fraction"],
           "profile.missing_fraction": report["profile"].get("missing_fraction")}
    for key in ("relative_error", "paired_relative_error"):
        for s, v in zip(report["scales_m"], report["roughness"][key]):
            row["roughness.%s.%gmm" % (key, s * 1e3)] = v
    return [row]


def mean(values):
    values = [v for v in values if math.isfinite(v)]
    return sum(values) / len(values) if values else math.nan


def cell(values, scale=100.0, digits=0, sign="+"):
    """Seed mean, with the seeds' range when it is wider than one unit of the last digit."""
    finite = [v * scale for v in values if math.isfinite(v)]
    if not finite:
        return "-"
    m = sum(finite) / len(finite)
    f = "%" + sign + "." + str(digits) + "f"
    text = f % m
    if max(finite) - min(finite) > 1.0:
        text += " (" + f % min(finite) + ".." + f % max(finite) + ")"
    return text


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("--figure", default="")
    ap.add_argument("--scales", default="20,50,100,180")
    ap.add_argument("--fit", default="", help="classes to fit the occlusion gain on")
    ap.add_argument("--x", default="hidden", choices=["hidden", "missing"],
                    help="the figure's abscissa: hidden or missing fraction")
    args = ap.parse_args(argv[1:])
    scales = [s.strip() for s in args.scales.split(",")]
    rows = []
    for d in args.dirs:
        rows += rows_of(d)
    groups = OrderedDict()
    for r in rows:
        height = number(r.get("sensor.camera.height_m", "0.27"))
        key = (r["terrain.base.type"], "%.2f" % (0.27 if math.isnan(height) else height),
               "%.2f" % number(r["sensor.laser.ahead_m"]))
        groups.setdefault(key, []).append(r)
    head = ("| class | camera height (m) | laser ahead (m) | view (deg) | seeds | hidden (%) | "
            "missing (%) | " + " | ".join(
                "%s mm: vs ground / vs paired (%%)" % s for s in scales) + " |")
    print(head)
    print("|" + " --- |" * (7 + len(scales)))
    points = []
    for (cls, height, ahead), rs in groups.items():
        view = math.degrees(math.atan2(float(height), float(ahead)))
        hidden = [number(r.get("profile.hidden_fraction")) for r in rs]
        missing = [number(r.get("profile.missing_fraction")) for r in rs]
        cells = []
        for s in scales:
            g = [number(r.get("roughness.relative_error.%smm" % s)) for r in rs]
            p = [number(r.get("roughness.paired_relative_error.%smm" % s)) for r in rs]
            cells.append("%s / %s" % (cell(g), cell(p)))
            points.append((cls, round(view), s,
                           mean(missing if args.x == "missing" else hidden), mean(g)))
        print("| %s | %s | %s | %.0f | %s | %s %% | %s %% | %s |" % (
            cls, height, ahead, view, ",".join(r["seed"] for r in rs),
            cell(hidden, digits=1, sign=""), cell(missing, digits=1, sign=""),
            " | ".join(cells)))
    if args.figure:
        figure(points, scales, args.figure, args.x)
    if args.fit:
        fit_gain(rows, args.fit.split(","))
    return 0


def fit_gain(rows, classes):
    """Least-squares occlusion gain over the classes' runs and scales >= 20 mm."""
    samples = []  # (run label, a, f)
    for r in rows:
        if r["terrain.base.type"] not in classes:
            continue
        f = number(r.get("roughness.occlusion_missing_fraction"))
        label = "%s h %s ahead %s seed %s" % (r["terrain.base.type"],
                                             r.get("sensor.camera.height_m", "0.27"),
                                             r["sensor.laser.ahead_m"], r["seed"])
        for col, v in r.items():
            prefix = "roughness.relative_error."
            if col.startswith(prefix) and number(col[len(prefix):-2]) >= 20:
                a = 1 + number(v)
                if math.isfinite(a) and math.isfinite(f):
                    samples.append((label, a, f))
    num = sum(a * f * (1 - a) for _, a, f in samples)
    den = sum((a * f) ** 2 for _, a, f in samples)
    g = num / den if den > 0 else math.nan
    print("\nocclusion gain fitted on %s (%d run-scales): g = %.3f" % (
        ",".join(classes), len(samples), g))
    print("| run | missing (%) | worst error >= 20 mm, off (%) | with g (%) |")
    print("| --- | --- | --- | --- |")
    runs = OrderedDict()
    for label, a, f in samples:
        runs.setdefault(label, []).append((a, f))
    for label, v in runs.items():
        off = max((a - 1 for a, _ in v), key=abs)
        on = max((a * (1 + g * f) - 1 for a, f in v), key=abs)
        print("| %s | %.1f | %+.1f | %+.1f |" % (label, 100 * v[0][1], 100 * off, 100 * on))


def figure(points, scales, path, x="hidden"):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    classes = list(OrderedDict.fromkeys(p[0] for p in points))
    aheads = sorted(set(p[1] for p in points))
    markers = "osD^v<>pPX"
    colours = plt.cm.viridis([i / max(1, len(aheads) - 1) for i in range(len(aheads))])
    fig, axes = plt.subplots(1, len(scales), figsize=(3.2 * len(scales), 3.6), sharey=True)
    if len(scales) == 1:
        axes = [axes]
    for ax, s in zip(axes, scales):
        for ci, cls in enumerate(classes):
            for ai, a in enumerate(aheads):
                for p in points:
                    if p[0] == cls and p[1] == a and p[2] == s and math.isfinite(p[4]):
                        ax.plot(100 * p[3], 100 * p[4], markers[ci % len(markers)],
                                color=colours[ai], mec="black", mew=0.5,
                                label=cls if ai == len(aheads) // 2 else None)
        ax.axhline(0, color="grey", lw=0.8)
        ax.axhspan(-10, 10, color="grey", alpha=0.12)
        ax.set_title("%s mm" % s)
        ax.set_xlabel("stripe hidden from the camera [%]" if x == "hidden" else
                      "stripe rows without a height [%]")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("sigma error vs ground truth [%]")
    handles, labels = axes[0].get_legend_handles_labels()
    for ai, a in enumerate(aheads):
        handles.append(plt.Line2D([], [], marker="o", ls="", color=colours[ai]))
        labels.append("plane viewed %d deg down" % a)
    fig.legend(handles, labels, loc="center right", fontsize=8)
    fig.tight_layout(rect=(0, 0, 0.84, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(path)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
