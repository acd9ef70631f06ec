#!/usr/bin/env python3
"""Tables of docs/templates.md ("Transfer across conditions") from the output folder of

    roughscan templates transfer scenarios/sweeps/template_transfer.yaml --out DIR

DIR/transfer.csv gives the accuracy of every (form, templates, condition, cue);
DIR/features.csv the mean and std of every feature per condition and class.
Prints markdown: the transfer matrix of one signature form (--form, default the shipped
one), the forms compared, and how far each feature moves from the shade per condition.
"""
import argparse
import csv
import math
import os
from collections import defaultdict


def load(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def matrix(rows, form):
    rows = [r for r in rows if r["form"] == form]
    templates = list(dict.fromkeys(r["templates"] for r in rows))
    conditions = list(dict.fromkeys(r["condition"] for r in rows))
    cell = {(r["templates"], r["condition"], r["cue"]): r for r in rows}
    out = ["| templates \\ classified in | " + " | ".join(conditions) + " |",
           "| --- |" + " --- |" * len(conditions)]
    for t in templates:
        cells = []
        for c in conditions:
            a = cell.get((t, c, "roughness+colour"))
            b = cell.get((t, c, "roughness"))
            fmt = lambda r: "-" if r is None else "%.3f" % float(r["accuracy"])
            bold = "**" if t == c else ""
            cells.append("%s%s / %s%s" % (bold, fmt(a), fmt(b), bold))
        out.append("| %s | %s |" % (t, " | ".join(cells)))
    # Accuracy, unknown and confidence (right and wrong) of the mixed templates.
    out.append("")
    out.append("| mixed templates | " + " | ".join(conditions) + " |")
    out.append("| --- |" + " --- |" * len(conditions))
    for cue in ("roughness+colour", "roughness"):
        for label, key in (("accuracy", "accuracy"),
                           ("unknown (of signatures)", "unknown"),
                           ("mean confidence of right", "mean_confidence_right"),
                           ("mean confidence of wrong", "mean_confidence_wrong"),
                           ("wrong: true>said:n", "confusions")):
            vals = []
            for c in conditions:
                r = cell.get(("mixed", c, cue))
                if r is None:
                    vals.append("-")
                elif key == "accuracy":
                    vals.append("%.3f" % float(r["accuracy"]))
                elif key == "mean_confidence_right" and key not in r:
                    vals.append("n/a")  # transfer.csv of a build before the column
                elif key == "mean_confidence_right":
                    right = round(float(r["accuracy"]) * int(r["signatures"]))
                    vals.append("%.2f (%d right)" % (float(r[key]), right) if right else "- (0 right)")
                elif key == "unknown":
                    vals.append("%s / %s" % (r["unknown"], r["signatures"]))
                elif key == "confusions":
                    vals.append(r.get("confusions", "").replace(";", ", ") or "none")
                else:
                    vals.append("%.2f (%s wrong)" % (float(r[key]), r["wrong"]) if int(r["wrong"]) else "- (0 wrong)")
            out.append("| %s, %s | %s |" % (cue, label, " | ".join(vals)))
    # Over every condition: the wrong signatures' mean confidence (the calibration goal).
    out.append("")
    for cue in ("roughness+colour", "roughness"):
        rs = [cell[("mixed", c, cue)] for c in conditions if ("mixed", c, cue) in cell]
        n = sum(int(r["signatures"]) for r in rs)
        wrong = sum(int(r["wrong"]) for r in rs)
        unknown = sum(int(r["unknown"]) for r in rs)
        conf = sum(int(r["wrong"]) * float(r["mean_confidence_wrong"]) for r in rs)
        out.append("- mixed, %s, every condition: %d of %d signatures wrong%s, %d unknown"
                   % (cue, wrong, n, " at a mean confidence of %.2f" % (conf / wrong) if wrong else "", unknown))
    return "\n".join(out)


def forms(rows):
    by = defaultdict(list)
    for r in rows:
        off = r["templates"] != r["condition"]
        kind = "mixed" if r["templates"] == "mixed" else ("single, off-diagonal" if off else "single, diagonal")
        by[(r["form"], kind, r["cue"])].append(float(r["accuracy"]))
    names = list(dict.fromkeys(r["form"] for r in rows))
    out = ["| form | single A, off-diagonal: mean / min (colour; roughness) | mixed: mean / min (colour; roughness) |",
           "| --- | --- | --- |"]
    for n in names:
        def s(kind):
            parts = []
            for cue in ("roughness+colour", "roughness"):
                v = by.get((n, kind, cue), [])
                parts.append("%.3f / %.3f" % (sum(v) / len(v), min(v)) if v else "-")
            return "; ".join(parts)
        out.append("| %s | %s | %s |" % (n, s("single, off-diagonal"), s("mixed")))
    return "\n".join(out)


def shifts(rows, reference, features):
    """Mean over classes of |mean_B - mean_ref| / std_ref per feature and condition."""
    stat = {(r["condition"], r["class"], r["feature"]): r for r in rows}
    conditions = [c for c in dict.fromkeys(r["condition"] for r in rows)
                  if not c.startswith("mixed_") and not c.endswith("_eval")]
    classes = list(dict.fromkeys(r["class"] for r in rows))
    out = ["| feature | " + " | ".join(c for c in conditions if c != reference) + " |",
           "| --- |" + " --- |" * (len(conditions) - 1)]
    for f in features:
        cells = []
        for c in conditions:
            if c == reference:
                continue
            v = []
            for k in classes:
                a, b = stat.get((reference, k, f)), stat.get((c, k, f))
                if not a or not b:
                    continue
                ma, sa, mb = float(a["mean"]), float(a["std"]), float(b["mean"])
                if all(map(math.isfinite, (ma, sa, mb))):
                    v.append(abs(mb - ma) / max(sa, 1e-6))
            cells.append("%.1f" % (sum(v) / len(v)) if v else "n/a")
        out.append("| %s | %s |" % (f, " | ".join(cells)))
    return "\n".join(out)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir")
    p.add_argument("--form", default="median+logchroma")
    a = p.parse_args()
    rows = load(os.path.join(a.dir, "transfer.csv"))
    print("Transfer matrix, form %s (cell: roughness+colour / roughness only):\n" % a.form)
    print(matrix(rows, a.form))
    print("\nSignature forms compared:\n")
    print(forms(rows))
    feats = ["ln_raw_10mm", "ln_corrected_10mm", "ln_raw_30mm", "ln_corrected_30mm",
             "ln_raw_100mm", "ln_corrected_100mm", "chroma_r", "chroma_g", "log_rg", "log_bg", "ln_texture"]
    print("\nShift of each feature from the shade, in shade spreads (mean over classes):\n")
    print(shifts(load(os.path.join(a.dir, "features.csv")), "shade", feats))


if __name__ == "__main__":
    main()
