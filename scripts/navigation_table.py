#!/usr/bin/python3
"""The navigation benchmark table (docs/navigation.md, "Benchmark") from sweep folders.

    /usr/bin/python3 scripts/navigation_table.py out/nav_layouts out/nav_layouts_graph:graph

Reads the finished runs of DIR (runs/*/sweep_run.json and report.json, so that a sweep
stopped before its end counts too; DIR/sweep.csv when there are none) of scenarios/sweeps/navigation_layouts.yaml (and of
navigation_layouts_graph.yaml; a ":NAME" suffix names a folder's variant when the sweep has
no navigation.labelling axis) and prints one markdown row per variant: runs, success (the
robot followed >= 10 m without leaving the path), distance followed (mean, min), cross-track
error (mean of the runs' means), traversable pixel accuracy of the labelling that drove (mean),
surveys (mean) and the runs' CPU and wall time summed; then one row per run with --runs, or
with --matrix one row per layout and light with each variant's distance followed (and the
stop of a run that failed) side by side; a layout a variant has not finished shows "-".
"""
import csv
import glob
import json
import math
import os
import sys

SUCCESS_M = 10.0
NAMES = {"roughness_colour": "roughness + colour (CSC)", "colour": "colour only (CSC)",
         "roughness": "roughness only (CSC)", "graph": "roughness + colour (graph baseline)"}


def num(row, key):
    try:
        return float(row.get(key, "nan"))
    except ValueError:
        return math.nan


def success(row):
    left = row.get("navigation.left_path", "false") in ("true", "1")
    return num(row, "navigation.distance_followed_m") >= SUCCESS_M and not left


def accuracy(row):
    # The labelling that drove: the CSC's; with the graph baseline driving the CSC does not
    # run (its accuracy is empty) and the baseline's is reported.
    a = num(row, "survey.traversable_pixel_accuracy")
    return a if not math.isnan(a) else num(row, "survey.baseline_traversable_pixel_accuracy")


def mean(values):
    values = [v for v in values if not math.isnan(v)]
    return sum(values) / len(values) if values else math.nan


def flatten(prefix, value, out):
    if isinstance(value, dict):
        for k, v in value.items():
            flatten(f"{prefix}.{k}" if prefix else k, v, out)
    elif not isinstance(value, list):
        out[prefix] = "true" if value is True else "false" if value is False else str(value)


def finished_runs(folder):
    # A sweep stopped before its end has no sweep.csv: the finished runs' own files.
    rows = []
    for run in sorted(glob.glob(f"{folder}/runs/*/sweep_run.json")):
        report = os.path.join(os.path.dirname(run), "report.json")
        if not os.path.exists(report):
            continue
        meta = json.load(open(run))
        row = {"seed": str(meta["seed"]), "timing.run_cpu_s": str(meta["timing"]["cpu_s"]),
               "timing.run_wall_s": str(meta["timing"]["wall_s"])}
        row.update({k: v for k, v in meta["params"]})
        data = json.load(open(report))
        flatten("navigation", data.get("navigation", {}), row)
        flatten("survey", data.get("survey", {}), row)
        rows.append(row)
    return rows


def load(args):
    rows = []
    for arg in args:
        folder, _, name = arg.partition(":")
        if not glob.glob(f"{folder}/runs/*/sweep_run.json"):
            with open(f"{folder}/sweep.csv", newline="") as f:
                found = list(csv.DictReader(f))
        else:
            found = finished_runs(folder)
        for r in found:
            r["variant"] = name or r.get("navigation.labelling", "roughness_colour")
            rows.append(r)
    return rows


def layout_key(r):
    def f(key):
        try:
            return float(r.get(key, "nan"))
        except ValueError:
            return math.nan
    return (f("terrain.regions.0.min_bend_radius_m"), f("terrain.regions.0.layout_seed"),
            f("lighting.sun.irradiance_w_m2"))


def print_matrix(rows, variants):
    names = list(variants)
    cells = {}
    for r in rows:
        ok = success(r)
        text = f"{num(r, 'navigation.distance_followed_m'):.2f}"
        if not ok:
            text += f" (no: {r.get('navigation.stop', '?')})"
        cells[(layout_key(r), r["variant"])] = text
    print("\n| bend radius m | layout seed | sun W/m² | "
          + " | ".join(f"{NAMES.get(n, n)}: followed m" for n in names) + " |")
    print("| --- | --- | --- | " + " | ".join("---" for _ in names) + " |")
    for key in sorted({k for k, _ in cells}):
        radius, seed, sun = key
        print(f"| {radius:g} | {seed:g} | {sun:g} | "
              + " | ".join(cells.get((key, n), "-") for n in names) + " |")


def main(argv):
    per_run = "--runs" in argv
    matrix = "--matrix" in argv
    rows = load([a for a in argv if a not in ("--runs", "--matrix")])
    if not rows:
        sys.exit("no finished runs")
    variants = {}
    for r in rows:
        variants.setdefault(r["variant"], []).append(r)
    print("| labelling | runs | success | followed m mean (min) | cross-track mean m "
          "| traversable acc | surveys | run CPU s | run wall s |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, g in variants.items():
        followed = [num(r, "navigation.distance_followed_m") for r in g]
        print(f"| {NAMES.get(name, name)} | {len(g)} | {sum(map(success, g))}/{len(g)} "
              f"| {mean(followed):.2f} ({min(followed):.2f}) "
              f"| {mean([num(r, 'navigation.cross_track_error_mean_m') for r in g]):.3f} "
              f"| {mean([accuracy(r) for r in g]):.3f} "
              f"| {mean([num(r, 'navigation.surveys') for r in g]):.1f} "
              f"| {sum(num(r, 'timing.run_cpu_s') for r in g):.0f} "
              f"| {sum(num(r, 'timing.run_wall_s') for r in g):.0f} |")
    if matrix:
        print_matrix(rows, variants)
    if not per_run:
        return
    print("\n| labelling | bend radius m | layout seed | sun W/m² | followed m | success "
          "| cross-track mean m | traversable acc | surveys | stop |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        print(f"| {r['variant']} | {r.get('terrain.regions.0.min_bend_radius_m', '?')} "
              f"| {r.get('terrain.regions.0.layout_seed', '?')} "
              f"| {r.get('lighting.sun.irradiance_w_m2', '?')} "
              f"| {num(r, 'navigation.distance_followed_m'):.2f} "
              f"| {'yes' if success(r) else 'no'} "
              f"| {num(r, 'navigation.cross_track_error_mean_m'):.3f} "
              f"| {accuracy(r):.3f} "
              f"| {r.get('navigation.surveys', '?')} | {r.get('navigation.stop', '?')} |")


if __name__ == "__main__":
    main(sys.argv[1:])
