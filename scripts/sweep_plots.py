#!/usr/bin/python3
"""Plots of a sweep directory (roughscan sweep / sweep merge output).

    /usr/bin/python3 scripts/sweep_plots.py DIR [--metric COL]... [--x AXIS] [--y AXIS]
        [--out PREFIX] [--contour LEVEL] [--title TEXT]

Reads DIR/sweep.json (the axes) and DIR/sweep.csv (one row per run), averages every metric
over seeds, and draws per metric:
  - one varying axis: a line (mean, with the seed-to-seed standard deviation as a band);
  - two varying axes: a heatmap (x: first axis, y: second), each cell annotated;
  - more: a grid of such plots, one per value combination of the other axes (facets).
Axes with a single value are ignored. Axes whose positive values span >= 30x are drawn on
a log scale. `--contour LEVEL` draws that iso-line on heatmaps (e.g. 0.95 detection).

Derived metrics (computed from the report's columns when present):
  roughness.rel_error.<S>mm  = estimated_std / true_std - 1 at scale S
  roughness.abs_rel_error.<S>mm = |estimated_std / true_std - 1|
Writes PREFIX_<metric>.png (default PREFIX: DIR/figures/sweep) and prints each path.

`--threshold LEVEL` also prints, for the first metric, the smallest x-axis value whose
seed-mean reaches LEVEL, for every combination of the other axes: the smallest grid value,
and the crossing interpolated linearly between the last grid value below and the first at
or above the level (in log x when the axis is drawn on a log scale).
"""

import argparse
import csv
import json
import math
import os
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DEFAULT_METRICS = [
    "profile.detected_fraction",
    "roughness.abs_rel_error.100mm",
    "profile.height_rmse_m",
    "classification.accuracy",
]


def number(text):
    """The cell as a float, or None when empty or not a number."""
    try:
        v = float(text)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


def load(directory):
    with open(os.path.join(directory, "sweep.json")) as f:
        manifest = json.load(f)
    with open(os.path.join(directory, "sweep.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"sweep_plots: {directory}/sweep.csv has no runs")
    # Derived relative roughness error at each scale that has both columns: against the
    # ground truth (roughness.ground_true_std_m, issue 21; the report's relative_error), or
    # against roughness.true_std_m (the paired truth) in sweeps from before issue 21.
    for row in rows:
        for col in list(row.keys()):
            prefix = "roughness.estimated_std_m."
            if col.startswith(prefix):
                scale = col[len(prefix):]
                est = number(row[col])
                true = number(row.get("roughness.ground_true_std_m." + scale))
                if not true:
                    true = number(row.get("roughness.true_std_m." + scale))
                if est is not None and true:
                    rel = est / true - 1.0
                    row["roughness.rel_error." + scale] = repr(rel)
                    row["roughness.abs_rel_error." + scale] = repr(abs(rel))
    return manifest, rows


def axis_values(rows, axis):
    """Distinct values of an axis in the order they first appear (the sweep's order)."""
    seen = OrderedDict()
    for row in rows:
        seen.setdefault(row[axis], None)
    return list(seen)


def sort_values(values):
    nums = [number(v) for v in values]
    if all(n is not None for n in nums):
        return [v for _, v in sorted(zip(nums, values))]
    return values


def is_log(values):
    nums = [number(v) for v in values]
    if any(n is None or n <= 0 for n in nums):
        return False
    return max(nums) / min(nums) >= 30.0


def aggregate(rows, keys, metric):
    """Mean and standard deviation of `metric` over seeds, keyed by the axis values."""
    groups = {}
    for row in rows:
        v = number(row.get(metric))
        if v is None:
            continue
        groups.setdefault(tuple(row[k] for k in keys), []).append(v)
    out = {}
    for k, vs in groups.items():
        mean = sum(vs) / len(vs)
        std = math.sqrt(sum((x - mean) ** 2 for x in vs) / len(vs)) if len(vs) > 1 else 0.0
        out[k] = (mean, std)
    return out


def short(axis):
    return axis.split(".")[-1]


def draw_line(ax, rows, x_axis, metric):
    xs = sort_values(axis_values(rows, x_axis))
    stats = aggregate(rows, [x_axis], metric)
    pts = [(number(x), *stats[(x,)]) for x in xs if (x,) in stats and number(x) is not None]
    if not pts:
        labels = [x for x in xs if (x,) in stats]
        ax.bar(labels, [stats[(x,)][0] for x in labels],
               yerr=[stats[(x,)][1] for x in labels])
    else:
        x, m, s = zip(*pts)
        ax.plot(x, m, "o-")
        ax.fill_between(x, [a - b for a, b in zip(m, s)], [a + b for a, b in zip(m, s)],
                        alpha=0.25)
        if is_log(xs):
            ax.set_xscale("log")
    ax.set_xlabel(x_axis)
    ax.set_ylabel(metric)
    ax.grid(True, alpha=0.3)


def tick(v):
    """A tick label: numbers with 4 significant digits, other values as written."""
    n = number(v)
    return f"{n:.4g}" if n is not None else v


def draw_heatmap(ax, fig, rows, x_axis, y_axis, metric, contour, limits):
    xs = sort_values(axis_values(rows, x_axis))
    ys = sort_values(axis_values(rows, y_axis))
    stats = aggregate(rows, [x_axis, y_axis], metric)
    grid = [[stats.get((x, y), (math.nan, 0))[0] for x in xs] for y in ys]
    im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis", vmin=limits[0],
                   vmax=limits[1])
    ax.set_xticks(range(len(xs)))
    ax.set_xticklabels([tick(x) for x in xs], rotation=45, ha="right")
    ax.set_yticks(range(len(ys)))
    ax.set_yticklabels([tick(y) for y in ys])
    ax.set_xlabel(x_axis)
    ax.set_ylabel(y_axis)
    finite = [v for r in grid for v in r if not math.isnan(v)]
    mid = (limits[0] + limits[1]) / 2
    for j, r in enumerate(grid):
        for i, v in enumerate(r):
            if not math.isnan(v):
                ax.text(i, j, f"{v:.3g}", ha="center", va="center", fontsize=7,
                        color="black" if v > mid else "white")
    if contour is not None and len(xs) > 1 and len(ys) > 1 and finite:
        if min(finite) < contour < max(finite):
            cs = ax.contour(range(len(xs)), range(len(ys)), grid, levels=[contour],
                            colors="red", linewidths=1.5)
            ax.clabel(cs, fmt=f"{contour:g}", fontsize=8)
    fig.colorbar(im, ax=ax, label=metric)


def plot_metric(manifest, rows, metric, x_axis, y_axis, out_path, contour, title):
    varying = [a for a in manifest["axes"] if len(axis_values(rows, a)) > 1]
    x_axis = x_axis or (varying[0] if varying else None)
    if x_axis is None:
        return None
    if y_axis is None and len(varying) > 1:
        y_axis = next(a for a in varying if a != x_axis)
    facet_axes = [a for a in varying if a not in (x_axis, y_axis)]
    facets = [()]
    for a in facet_axes:
        facets = [f + (v,) for f in facets for v in sort_values(axis_values(rows, a))]
    # One colour scale for every facet, so panels compare by colour.
    means = [m for m, _ in aggregate(rows, list(manifest["axes"]), metric).values()]
    limits = (min(means), max(means)) if means else (0.0, 1.0)
    n = len(facets)
    cols = min(n, 3)
    nrows = (n + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(5.2 * cols, 4.2 * nrows), squeeze=False)
    for idx, facet in enumerate(facets):
        ax = axes[idx // cols][idx % cols]
        sub = [r for r in rows if tuple(r[a] for a in facet_axes) == facet]
        if y_axis:
            draw_heatmap(ax, fig, sub, x_axis, y_axis, metric, contour, limits)
        else:
            draw_line(ax, sub, x_axis, metric)
        if facet:
            ax.set_title(", ".join(f"{short(a)}={v}" for a, v in zip(facet_axes, facet)),
                         fontsize=9)
    for idx in range(n, nrows * cols):
        axes[idx // cols][idx % cols].axis("off")
    fig.suptitle(title or f"{manifest['name']}: {metric} (mean over seeds)")
    fig.tight_layout()
    os.makedirs(os.path.dirname(out_path) or ".", exist_ok=True)
    fig.savefig(out_path, dpi=110)
    plt.close(fig)
    return out_path


def thresholds(manifest, rows, metric, x_axis, level):
    """Lines 'other axes: smallest x with metric >= level' (see --threshold)."""
    varying = [a for a in manifest["axes"] if len(axis_values(rows, a)) > 1]
    x_axis = x_axis or varying[0]
    others = [a for a in varying if a != x_axis]
    xs = sort_values(axis_values(rows, x_axis))
    log_x = is_log(xs)
    stats = aggregate(rows, [x_axis] + others, metric)
    combos = [()]
    for a in others:
        combos = [c + (v,) for c in combos for v in sort_values(axis_values(rows, a))]
    lines = []
    for combo in combos:
        pts = [(number(x), stats[(x,) + combo][0]) for x in xs if (x,) + combo in stats]
        label = ", ".join(f"{short(a)}={v}" for a, v in zip(others, combo)) or "all"
        first = next((i for i, (_, m) in enumerate(pts) if m >= level), None)
        if first is None:
            xb, mb = max(pts, key=lambda p: p[1])
            lines.append(f"{label}: {metric} never reaches {level:g} "
                         f"(max {mb:.3f} at {short(x_axis)}={xb:g})")
            continue
        x1, m1 = pts[first]
        if first == 0:
            lines.append(f"{label}: {short(x_axis)} <= {x1:g} ({metric} {m1:.3f} at the "
                         f"smallest value)")
            continue
        x0, m0 = pts[first - 1]
        t = (level - m0) / (m1 - m0)
        if log_x:
            xc = math.exp(math.log(x0) + t * (math.log(x1) - math.log(x0)))
        else:
            xc = x0 + t * (x1 - x0)
        lines.append(f"{label}: smallest {short(x_axis)} with {metric} >= {level:g}: "
                     f"{xc:.3g} interpolated (grid: {x0:g} gives {m0:.3f}, {x1:g} gives "
                     f"{m1:.3f})")
    return lines


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("dir")
    p.add_argument("--metric", action="append", help="a sweep.csv column (repeatable)")
    p.add_argument("--x", help="axis on x (default: the first varying axis)")
    p.add_argument("--y", help="axis on y for a heatmap (default: the second varying axis)")
    p.add_argument("--out", help="output prefix (default: DIR/figures/sweep)")
    p.add_argument("--contour", type=float, help="iso-line level on heatmaps")
    p.add_argument("--title")
    p.add_argument("--threshold", type=float,
                   help="print the smallest x reaching this level of the first metric")
    p.add_argument("--no-plots", action="store_true", help="only print (with --threshold)")
    args = p.parse_args()
    manifest, rows = load(args.dir)
    metrics = args.metric or [m for m in DEFAULT_METRICS if m in rows[0]]
    prefix = args.out or os.path.join(args.dir, "figures", "sweep")
    if args.threshold is not None:
        for line in thresholds(manifest, rows, metrics[0], args.x, args.threshold):
            print(line)
    for metric in [] if args.no_plots else metrics:
        if metric not in rows[0]:
            sys.exit(f"sweep_plots: no column '{metric}' in {args.dir}/sweep.csv")
        safe = metric.replace(".", "_")
        path = plot_metric(manifest, rows, metric, args.x, args.y, f"{prefix}_{safe}.png",
                           args.contour, args.title)
        if path:
            print(path)


if __name__ == "__main__":
    main()
