#!/usr/bin/python3
"""Figures of one `roughscan run` from its report.json and series.csv.

Usage: /usr/bin/python3 scripts/figures.py OUT_DIR

Writes OUT_DIR/figures/:
  multiscale_std.png        estimated vs true multiscale std (run averages), log-log
  std_100mm_vs_distance.png running-average std at the 100 mm scale (or the nearest scale)
                            against distance travelled, estimated and true
Runs with Debian's matplotlib (python3-matplotlib); no other modules needed.
"""

import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def to_float(text):
    """A CSV/JSON cell as a float; empty or null is NaN."""
    if text is None or text == "":
        return math.nan
    return float(text)


def read_series(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def scale_label(scale_m):
    """The column suffix roughscan writes for a scale ("100mm", "12.5mm")."""
    return "%.6gmm" % (scale_m * 1000.0)


def no_data_figure(report, title, what, out_path, figsize):
    """A figure that says it has no data, and why (the run's warnings), instead of axes."""
    import textwrap

    fig = plt.figure(figsize=figsize)
    lines = ["No data: %s." % what]
    for w in report.get("warnings", []):
        lines.append("")
        lines.extend(textwrap.wrap("warning [%s]: %s" % (w["code"], w["message"]), 70))
    if len(lines) == 1:
        lines.append("(report.json has no warning that explains it)")
    fig.text(0.05, 0.92, title, fontsize=11, weight="bold", va="top")
    fig.text(0.05, 0.82, "\n".join(lines), fontsize=8, va="top", family="monospace")
    fig.savefig(out_path, dpi=120)
    plt.close(fig)


def multiscale_figure(report, out_path):
    scales_mm = [s * 1e3 for s in report["scales_m"]]
    est = [to_float(v) * 1e3 for v in report["roughness"]["estimated_std_m"]]
    true = [to_float(v) * 1e3 for v in report["roughness"]["true_std_m"]]
    title = "%s: multiscale roughness, %d frames" % (report["scenario"], report["frames"])
    if not any(math.isfinite(v) for v in est):
        no_data_figure(report, title, "no frame measured a roughness at any scale", out_path,
                       (5.5, 4.2))
        return
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    ax.loglog(scales_mm, est, "o-", color="tab:red", label="estimated")
    if any(math.isfinite(v) for v in true):
        ax.loglog(scales_mm, true, "s--", color="black", mfc="none", label="true (simulator)")
    ax.set_xlabel("scale (window width) [mm]")
    ax.set_ylabel("detrended std of height [mm]")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)


def distance_figure(report, rows, out_path):
    scales = report["scales_m"]
    if not scales or not rows:
        return False
    # The headline scale of the paper's Fig. 4, or the nearest one the run has.
    scale = min(scales, key=lambda s: abs(math.log(s / 0.1)))
    label = scale_label(scale)
    x = [to_float(r["distance_m"]) for r in rows]
    x_name = "distance travelled [m]"
    if not any(math.isfinite(v) for v in x):
        x = [to_float(r["frame"]) for r in rows]
        x_name = "frame"
    avg = [to_float(r.get("avg_std_" + label)) * 1e3 for r in rows]
    true = [to_float(r.get("true_avg_std_" + label)) * 1e3 for r in rows]
    k = report["roughness"]["running_average_frames"]
    if not any(math.isfinite(v) for v in avg):
        no_data_figure(report, "%s: roughness along the run" % report["scenario"],
                       "no frame has a running-average std at %s" % label.replace("mm", " mm"),
                       out_path, (6.5, 3.8))
        return True
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    ax.plot(x, avg, "-", color="tab:red", label="estimated, %d-frame average" % k)
    if any(math.isfinite(v) for v in true):
        ax.plot(x, true, "--", color="black", label="true, %d-frame average" % k)
    ax.set_xlabel(x_name)
    ax.set_ylabel("std at %s [mm]" % label.replace("mm", " mm"))
    ax.set_title("%s: roughness along the run" % report["scenario"])
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)
    return True


def main(argv):
    if len(argv) != 2:
        sys.stderr.write("usage: figures.py OUT_DIR\n")
        return 2
    out = argv[1]
    with open(os.path.join(out, "report.json")) as f:
        report = json.load(f)
    rows = read_series(os.path.join(out, "series.csv"))
    fig_dir = os.path.join(out, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    multiscale_figure(report, os.path.join(fig_dir, "multiscale_std.png"))
    distance_figure(report, rows, os.path.join(fig_dir, "std_100mm_vs_distance.png"))
    # The paper's experiments (survey, edges, stages, classification).
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import experiment_figures  # noqa: E402

    experiment_figures.make(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
