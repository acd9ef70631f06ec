#!/usr/bin/python3
"""Figures of the paper's experiments (issue 5).

Usage: /usr/bin/python3 scripts/experiment_figures.py OUT_DIR
(also called by scripts/figures.py, so `roughscan run` makes them itself)

Reads OUT_DIR/report.json, series.csv and stages/; writes, when the report has the
section that feeds it:
  figures/surface_survey.png      Fig. 3: multiscale std per surface class, measured
                                  (solid) and true (dashed), log-log; the paper's frame
                                  average with its 95 % interval (batch means over the
                                  class's frames in series.csv) and the typical (median)
                                  frame (no interval)                        [survey]
  figures/edge_crossing.png       Fig. 4: std at the edge scale, K-frame running average
                                  with its 95 % band, against distance; measured and
                                  true; true edges (grey
                                  bands) and located edges (dashed)          [boundary]
  figures/stripe_stages.png       Fig. 2: original frame with the stripe window,
                                  differenced red (or R - G) plane, extracted profile, profile with
                                  the trend removed                          [stages]
  figures/confusion.png           confusion matrix of the settled frames     [classification]
roughscan itself writes OUT_DIR/report.html after this script (app/report_html.hpp).
Runs with Debian's matplotlib (python3-matplotlib); no other modules needed.
"""

import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

# One colour per class, the same in every figure.
CLASS_COLOURS = {
    "smooth": "tab:gray",
    "dirt": "tab:brown",
    "grass": "tab:green",
    "mulch": "tab:orange",
    "gravel": "tab:blue",
    "coarse_gravel": "tab:purple",
    "rough_paper": "tab:pink",
}


def to_float(text):
    if text is None or text == "":
        return math.nan
    return float(text)


def scale_label(scale_m):
    return "%.6gmm" % (scale_m * 1000.0)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


# Two-sided 95 % Student t quantiles t_{0.975, dof}, dof = 1 .. 9 (batch means of at most
# 10 batches, as core::SummariseRoughness).
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262]


def batch_means_interval(values, max_batches=10):
    """95 % interval of sqrt(mean(values)) for chronological per-frame variances, by batch
    means as core::SummariseRoughness: B = min(10, n) runs of consecutive frames, mean +- t
    sd(batch means) / sqrt(B) on the variance, square-rooted (a negative end becomes 0).
    (nan, nan) with fewer than 2 values."""
    n = len(values)
    if n < 2:
        return math.nan, math.nan
    b = min(max_batches, n)
    means = []
    for k in range(b):
        lo, hi = n * k // b, n * (k + 1) // b
        means.append(sum(values[lo:hi]) / (hi - lo))
    mean = sum(values) / n
    mb = sum(means) / b
    sd = math.sqrt(max(0.0, sum((m - mb) ** 2 for m in means) / (b - 1)))
    half = T975[b - 2] * sd / math.sqrt(b)
    return math.sqrt(max(0.0, mean - half)), math.sqrt(max(0.0, mean + half))


def class_intervals(rows, classes, scales_m):
    """Per class and scale the 95 % interval (mm) of the frame-average std, from the frames
    of series.csv whose true class it is (their est_std_<s>, chronological)."""
    out = {}
    for name in classes:
        per_scale = []
        for s in scales_m:
            col = "est_std_" + scale_label(s)
            v = [to_float(r.get(col)) ** 2 for r in rows if r.get("true_class") == name]
            v = [x for x in v if math.isfinite(x)]
            lo, hi = batch_means_interval(v)
            per_scale.append((lo * 1e3, hi * 1e3))
        out[name] = per_scale
    return out


def survey_figure(report, out_path, rows=None):
    s = report["survey"]
    scales_mm = [v * 1e3 for v in s["scales_m"]]
    intervals = class_intervals(rows or [], s["classes"], s["scales_m"])
    # Left: the paper's 240-frame average (sqrt of the mean per-frame variance); right,
    # when the report has it: the typical frame (sqrt of the median per-frame variance).
    panels = [("frame average (the paper's)", s)]
    if "median_frame" in s:
        panels.append(("typical frame (median over frames)", s["median_frame"]))
    fig, axes = plt.subplots(1, len(panels), figsize=(6.0 * len(panels), 4.8), sharey=True,
                             squeeze=False)
    for ax, (title, stat) in zip(axes[0], panels):
        for i, name in enumerate(s["classes"]):
            colour = CLASS_COLOURS.get(name, None)
            est = [to_float(v) * 1e3 for v in stat["estimated_std_m"][i]]
            true = [to_float(v) * 1e3 for v in stat["true_std_m"][i]]
            line, = ax.loglog(scales_mm, est, "o-", color=colour,
                              label="%s (%d frames)" % (name, s["frames"][i]))
            # The frame average's 95 % interval (batch means over the class's frames).
            ci = intervals.get(name, [])
            if stat is s and any(math.isfinite(lo) for lo, _ in ci):
                lo = [max(0.0, e - a) if math.isfinite(a) else 0.0 for e, (a, _) in zip(est, ci)]
                hi = [max(0.0, b - e) if math.isfinite(b) else 0.0 for e, (_, b) in zip(est, ci)]
                ax.errorbar(scales_mm, est, yerr=[lo, hi], fmt="none", ecolor=line.get_color(),
                            capsize=2, lw=1)
            if any(math.isfinite(v) for v in true):
                ax.loglog(scales_mm, true, "s--", color=colour, mfc="none", alpha=0.8)
        ax.plot([], [], "k-o", label="measured")
        ax.plot([], [], "k--s", mfc="none", label="true (simulator)")
        if stat is s:
            ax.errorbar([], [], yerr=[], fmt="none", ecolor="k", capsize=2,
                        label="95 % interval (batch means)")
        ax.set_xlabel("scale (window width) [mm]")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("detrended std of height [mm]")
    # One legend below the panels, clear of the curves.
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.suptitle("%s: multiscale roughness per surface" % report["scenario"])
    fig.tight_layout(rect=(0, 0.13, 1, 1))
    fig.legend(handles, labels, loc="lower center", ncol=5, fontsize=7)
    fig.savefig(out_path, dpi=120)
    plt.close(fig)


def edge_figure(report, rows, out_path):
    b = report["boundary"]
    label = scale_label(b["scale_m"])
    k = report["roughness"]["running_average_frames"]
    x = [to_float(r["distance_m"]) for r in rows]
    avg = [to_float(r.get("avg_std_" + label)) * 1e3 for r in rows]
    true = [to_float(r.get("true_avg_std_" + label)) * 1e3 for r in rows]
    inst = [to_float(r.get("est_std_" + label)) * 1e3 for r in rows]
    fig, ax = plt.subplots(figsize=(7.0, 4.0))
    ax.plot(x, inst, ".", color="tab:red", alpha=0.25, ms=3, label="measured, per frame")
    ax.plot(x, avg, "-", color="tab:red", lw=2, label="measured, %d-frame average" % k)
    # The running average's 95 % interval (series.csv from the noise-floor version on).
    if rows and ("avg_std_ci_low_" + label) in rows[0]:
        lo = [to_float(r.get("avg_std_ci_low_" + label)) * 1e3 for r in rows]
        hi = [to_float(r.get("avg_std_ci_high_" + label)) * 1e3 for r in rows]
        ax.fill_between(x, lo, hi, color="tab:red", alpha=0.2, lw=0, label="95 % interval")
    if any(math.isfinite(v) for v in true):
        ax.plot(x, true, "--", color="black", label="true, %d-frame average" % k)
    true_edges = [to_float(v) for v in b["true_edges_m"]]
    if len(true_edges) >= 2:
        ax.axvspan(true_edges[0], true_edges[1], color="0.85", zorder=0, label="true path")
    for e in true_edges:
        ax.axvline(e, color="0.4", lw=1)
    for i, e in enumerate(b["estimated_edges_m"]):
        ax.axvline(to_float(e), color="tab:blue", ls="--", lw=1.2,
                   label="located edges" if i == 0 else None)
    errors = ", ".join("%+.1f cm" % (to_float(e) * 100) for e in b["edge_error_m"] if e is not None)
    ax.set_xlabel("distance travelled [m]")
    ax.set_ylabel("std at %s [mm]" % label.replace("mm", " mm"))
    ax.set_title("%s: edge errors %s" % (report["scenario"], errors or "-"), fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)


def stages_figure(out, report, out_path):
    st = report["stages"]
    d = os.path.join(out, "stages")
    original = mpimg.imread(os.path.join(d, "original.png"))
    diff = mpimg.imread(os.path.join(d, "difference.png"))
    signal = "red channel" if st.get("signal", "red") == "red" else "R - G plane"
    extraction = st.get("extraction", "max")
    rows = read_csv(os.path.join(d, "profile.csv"))
    x, y, w, h = st["window_px"]
    fig, axes = plt.subplots(2, 2, figsize=(9.0, 7.0))
    ax = axes[0][0]
    ax.imshow(original)
    ax.add_patch(plt.Rectangle((x - 0.5, y - 0.5), w, h, fill=False, ec="yellow", lw=1.2))
    ax.set_title("(a) frame %d with the stripe window" % st["frame"], fontsize=9)
    ax.set_xlabel("column [px]")
    ax.set_ylabel("row [px]")
    ax = axes[0][1]
    ax.imshow(diff, cmap="gray", extent=(x - 0.5, x + w - 0.5, y + h - 0.5, y - 0.5))
    cols = [to_float(r["col_px"]) for r in rows]
    rr = [int(r["row"]) for r in rows]
    ax.plot(cols, rr, ".", color="tab:red", ms=1.5, label="stripe per row (%s)" % extraction)
    ax.set_title("(b) %s after frame differencing" % signal, fontsize=9)
    ax.set_xlabel("column [px]")
    ax.set_ylabel("row [px]")
    ax.legend(fontsize=7, loc="lower right")
    lat = [to_float(r["lateral_m"]) * 1e3 for r in rows]
    ax = axes[1][0]
    ax.plot(lat, [to_float(r["height_m"]) * 1e3 for r in rows], "-", color="tab:red", lw=1,
            label="extracted")
    ax.plot(lat, [to_float(r["true_height_m"]) * 1e3 for r in rows], "--", color="black", lw=0.8,
            label="true")
    ax.set_title("(c) extracted elevation profile", fontsize=9)
    ax.set_xlabel("lateral position [mm]")
    ax.set_ylabel("height [mm]")
    ax.legend(fontsize=7)
    ax = axes[1][1]
    ax.plot(lat, [to_float(r["detrended_m"]) * 1e3 for r in rows], "-", color="tab:red", lw=1,
            label="extracted")
    ax.plot(lat, [to_float(r["true_detrended_m"]) * 1e3 for r in rows], "--", color="black",
            lw=0.8, label="true")
    ax.set_title("(d) profile with the trend removed (whole width)", fontsize=9)
    ax.set_xlabel("lateral position [mm]")
    ax.set_ylabel("height [mm]")
    ax.legend(fontsize=7)
    for a in axes[1]:
        a.grid(True, alpha=0.3)
    fig.suptitle("%s: stages of stripe extraction" % report["scenario"], fontsize=10)
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)


def confusion_figure(report, out_path):
    c = report["classification"]
    m = c["confusion"]
    rows = c["classes"]
    cols = c["confusion_columns"]
    fig, ax = plt.subplots(figsize=(6.5, 5.2))
    totals = [max(1, sum(r)) for r in m]
    norm = [[v / t for v in r] for r, t in zip(m, totals)]
    ax.imshow(norm, cmap="Blues", vmin=0, vmax=1)
    for i, r in enumerate(m):
        for j, v in enumerate(r):
            if v:
                ax.text(j, i, str(v), ha="center", va="center", fontsize=7,
                        color="white" if norm[i][j] > 0.6 else "black")
    ax.set_xticks(range(len(cols)))
    ax.set_xticklabels(cols, rotation=45, ha="right", fontsize=8)
    ax.set_yticks(range(len(rows)))
    ax.set_yticklabels(rows, fontsize=8)
    ax.set_xlabel("estimated class")
    ax.set_ylabel("true class")
    acc = c["accuracy"]
    ax.set_title("accuracy %s over %d settled frames (%s%s)" % (
        "%.1f %%" % (100 * acc) if acc is not None else "-", c["frames_scored"], c["distance"],
        ", colour" if c["colour"] else ""), fontsize=9)
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)


def make(out):
    with open(os.path.join(out, "report.json")) as f:
        report = json.load(f)
    fig_dir = os.path.join(out, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    series = os.path.join(out, "series.csv")
    rows = read_csv(series) if os.path.exists(series) else []
    if "survey" in report:
        survey_figure(report, os.path.join(fig_dir, "surface_survey.png"), rows)
    if "boundary" in report:
        edge_figure(report, rows, os.path.join(fig_dir, "edge_crossing.png"))
    if report.get("stages", {}).get("frame") is not None:
        stages_figure(out, report, os.path.join(fig_dir, "stripe_stages.png"))
    if "classification" in report:
        confusion_figure(report, os.path.join(fig_dir, "confusion.png"))


def main(argv):
    if len(argv) != 2:
        sys.stderr.write("usage: experiment_figures.py OUT_DIR\n")
        return 2
    make(argv[1])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
