#!/usr/bin/python3
"""Figures of one `roughscan run` from its report.json and series.csv.

Usage: /usr/bin/python3 scripts/figures.py [--wait] OUT_DIR

--wait: import first, then wait for a line `draw` on standard input before reading OUT_DIR;
end of input without it exits 0 and draws nothing. `roughscan run` starts the script this way
before its frames, which hides the interpreter's start and matplotlib's import behind them
(app/runner.hpp, FigureProcess).

Writes OUT_DIR/figures/:
  multiscale_std.png        estimated vs true multiscale std (run averages), log-log, with
                            the 95 % interval as error bars, the uncorrected std and the
                            noise floor (docs/roughness.md, "Noise floor")
  std_100mm_vs_distance.png running-average std at the 100 mm scale (or the nearest scale)
                            against distance travelled, estimated (with its 95 % band) and
                            true
Runs with Debian's matplotlib (python3-matplotlib); no other modules needed. Without it,
exits with status 3 and writes nothing.
"""

import csv
import json
import math
import os
import sys

# Exit status 3 without matplotlib: `roughscan run` then reports the figures as skipped
# (one interpreter start checks and draws, app/runner.cpp MakeFigures).
MISSING_MATPLOTLIB = 3
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
except ImportError:
    sys.exit(MISSING_MATPLOTLIB)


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
    rough = report["roughness"]
    est = [to_float(v) * 1e3 for v in rough["estimated_std_m"]]
    # The two truths (reports before issue 21 have only true_std_m, the paired one).
    ground = [to_float(v) * 1e3 for v in rough.get("ground_true_std_m", [])]
    true = [to_float(v) * 1e3 for v in rough.get("paired_true_std_m", rough["true_std_m"])]
    title = "%s: multiscale roughness, %d frames" % (report["scenario"], report["frames"])
    if not any(math.isfinite(v) for v in est):
        no_data_figure(report, title, "no frame measured a roughness at any scale", out_path,
                       (5.5, 4.2))
        return
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    # The headline with its 95 % interval (reports before the noise floor have none).
    ci = rough.get("std_ci95_m")
    if ci:
        lo = [e - to_float(c[0]) * 1e3 for e, c in zip(est, ci)]
        hi = [to_float(c[1]) * 1e3 - e for e, c in zip(est, ci)]
        lo = [max(0.0, v) if math.isfinite(v) else 0.0 for v in lo]
        hi = [max(0.0, v) if math.isfinite(v) else 0.0 for v in hi]
        name = "corrected" if rough.get("noise_correction") == "subtract" else "uncorrected"
        ax.errorbar(scales_mm, est, yerr=[lo, hi], fmt="o-", color="tab:red", capsize=3,
                    label="estimated (%s), 95 %% interval" % name)
        ax.set_xscale("log")
        ax.set_yscale("log")
        upper = rough.get("corrected_upper_bound", [])
        if name == "corrected" and any(upper):
            ax.plot([s for s, u in zip(scales_mm, upper) if u],
                    [e for e, u in zip(est, upper) if u], "v", color="tab:red", ms=9,
                    label="upper bound (below the noise floor)")
            ax.set_xscale("log")
        if name == "corrected":
            unc = [to_float(v) * 1e3 for v in rough["uncorrected_std_m"]]
            ax.loglog(scales_mm, unc, ".:", color="tab:orange", label="uncorrected (paper)")
        floor = [to_float(v) * 1e3 for v in rough.get("noise_floor_std_m", [])]
        if any(math.isfinite(v) and v > 0 for v in floor):
            ax.loglog(scales_mm, floor, "-", color="tab:gray", lw=1, label="noise floor")
    else:
        ax.loglog(scales_mm, est, "o-", color="tab:red", label="estimated")
    if any(math.isfinite(v) for v in ground):
        ax.loglog(scales_mm, ground, "s-", color="black", mfc="none",
                  label="ground truth (whole stripe)")
    if any(math.isfinite(v) for v in true):
        ax.loglog(scales_mm, true, "^--", color="tab:grey", mfc="none",
                  label="paired truth (measured positions)")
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
    ground = [to_float(r.get("ground_true_avg_std_" + label)) * 1e3 for r in rows]
    k = report["roughness"]["running_average_frames"]
    if not any(math.isfinite(v) for v in avg):
        no_data_figure(report, "%s: roughness along the run" % report["scenario"],
                       "no frame has a running-average std at %s" % label.replace("mm", " mm"),
                       out_path, (6.5, 3.8))
        return True
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    # The headline running average with its 95 % band (series before the noise floor: none).
    corrected = report["roughness"].get("noise_correction") == "subtract"
    prefix = "avg_corrected_" if corrected else "avg_std_"
    if rows and ("avg_std_ci_low_" + label) in rows[0]:
        if corrected:
            ax.plot(x, avg, ":", color="tab:orange", label="uncorrected, %d-frame average" % k)
            avg = [to_float(r.get("avg_corrected_std_" + label)) * 1e3 for r in rows]
        lo = [to_float(r.get(prefix + "ci_low_" + label)) * 1e3 for r in rows]
        hi = [to_float(r.get(prefix + "ci_high_" + label)) * 1e3 for r in rows]
        ax.fill_between(x, lo, hi, color="tab:red", alpha=0.2, lw=0, label="95 % interval")
        floor = [to_float(r.get("noise_floor_std_" + label)) * 1e3 for r in rows]
        ax.plot(x, floor, "-", color="tab:gray", lw=1, label="noise floor (frame)")
    ax.plot(x, avg, "-", color="tab:red",
            label="estimated%s, %d-frame average" % (" (corrected)" if corrected else "", k))
    if any(math.isfinite(v) for v in ground):
        ax.plot(x, ground, "-", color="black", label="ground truth, %d-frame average" % k)
    if any(math.isfinite(v) for v in true):
        ax.plot(x, true, "--", color="tab:grey", label="paired truth, %d-frame average" % k)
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
    args = argv[1:]
    wait = bool(args) and args[0] == "--wait"
    if wait:
        args = args[1:]
    if len(args) != 1:
        sys.stderr.write("usage: figures.py [--wait] OUT_DIR\n")
        return 2
    out = args[0]
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import experiment_figures  # noqa: E402  (imported before the wait too)

    if wait and sys.stdin.readline().strip() != "draw":
        return 0
    with open(os.path.join(out, "report.json")) as f:
        report = json.load(f)
    rows = read_series(os.path.join(out, "series.csv"))
    fig_dir = os.path.join(out, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    multiscale_figure(report, os.path.join(fig_dir, "multiscale_std.png"))
    distance_figure(report, rows, os.path.join(fig_dir, "std_100mm_vs_distance.png"))
    # The paper's experiments (survey, edges, stages, classification).
    experiment_figures.make(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
