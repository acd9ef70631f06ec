#!/usr/bin/python3
"""The navigation benchmark table (docs/navigation.md, "Benchmark") from a sweep folder.

    /usr/bin/python3 scripts/navigation_table.py out/nav_layouts [MORE_DIRS...]

Reads DIR/sweep.csv of scenarios/sweeps/navigation_layouts.yaml (one row per finished
run) and prints one markdown row per run (bend radius, sun, seed, distance followed,
success, cross-track error, traversable accuracy of the CSC labelling and of the graph
baseline, stop rule, wall time) and a summary line per light level and overall.
Success: the robot followed >= 10 m without leaving the path.
"""
import csv
import math
import sys

SUCCESS_M = 10.0


def num(row, key):
    try:
        return float(row.get(key, "nan"))
    except ValueError:
        return math.nan


def main(dirs):
    rows = []
    for d in dirs:
        with open(f"{d}/sweep.csv", newline="") as f:
            rows += list(csv.DictReader(f))
    if not rows:
        sys.exit("no finished runs")
    print("| bend radius m | sun W/m² | seed | followed m | success | cross-track mean m "
          "| CSC acc | graph acc | surveys | stop | wall s |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    groups = {}
    for r in rows:
        followed = num(r, "navigation.distance_followed_m")
        ok = followed >= SUCCESS_M and r.get("navigation.left_path", "") in ("false", "0", "")
        sun = r.get("lighting.sun.irradiance_w_m2", "?")
        groups.setdefault(sun, []).append((ok, followed, r))
        print(f"| {r.get('terrain.regions.0.min_bend_radius_m', '?')} | {sun} | {r['seed']} "
              f"| {followed:.2f} | {'yes' if ok else 'no'} "
              f"| {num(r, 'navigation.cross_track_error_mean_m'):.3f} "
              f"| {num(r, 'survey.traversable_pixel_accuracy'):.3f} "
              f"| {num(r, 'survey.baseline_traversable_pixel_accuracy'):.3f} "
              f"| {r.get('navigation.surveys', '?')} | {r.get('navigation.stop', '?')} "
              f"| {num(r, 'timing.run_wall_s'):.0f} |")
    everything = [g for v in groups.values() for g in v]
    for name, g in list(groups.items()) + [("all", everything)]:
        n_ok = sum(ok for ok, _, _ in g)
        followed = sorted(f for _, f, _ in g)
        print(f"\nsun {name}: {n_ok} of {len(g)} followed >= {SUCCESS_M:g} m; "
              f"distance median {followed[len(followed) // 2]:.2f} m, min {followed[0]:.2f} m")
    wall = sum(num(r, "timing.run_wall_s") for r in rows)
    cpu = sum(num(r, "timing.run_cpu_s") for r in rows)
    print(f"\nrun wall time summed {wall:.0f} s, run CPU {cpu:.0f} s over {len(rows)} runs")


if __name__ == "__main__":
    main(sys.argv[1:])
