#!/usr/bin/python3
"""The numbers docs/experiments.md quotes, produced by running the shipped experiments.

    /usr/bin/python3 scripts/doc_numbers.py experiments [--out out/doc_numbers] [--reuse]
        [--exe build/app/roughscan] [--crossing-seeds 1-6] [--survey-seeds 1-3]

Runs, from the repository root, `roughscan run scenarios/NAME.yaml --seed N --no-figures
--quiet --out OUT/NAME_sN` for stripe_stages (seed 1), dirt_path_crossing (the crossing
seeds) and surface_survey (the survey seeds), each under `nice -n 10`, and prints in
markdown the tables of docs/experiments.md: the stage frame's profile against the truth,
the survey's per-class std (typical frame and frame average, the first survey seed), the
survey's classification per seed, the crossing's edges and classes per seed, and each
run's wall and CPU time with the load average at its start. Every number comes from the
runs' report.json (and stages/profile.csv); the timing from the child's resource usage.
With --reuse a run whose folder already holds report.json and doc_timing.json is not run
again (the tables are printed from it). With --check PAGE the script also exits 1 when a
printed table (other than the run times, which depend on the machine's load) is not in
PAGE line for line, naming the table: `--reuse --check docs/experiments.md` after a change
says whether the page still holds. Evaluation seeds: the default templates were built on
900001-900006 (scenarios/plans/templates_mixed.yaml), so every seed here is unseen by them.
"""
import argparse
import csv
import json
import math
import os
import resource
import shutil
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCALES_SHOWN_M = (0.01, 0.03, 0.1, 0.18)
STAGE_TOLERANCE_M = 2.4e-3  # 2 px of the stage frame's stripe (docs/experiments.md, Fig. 2)


def seeds(text):
    """'1-6' or '1,3,5' -> [1, ..., 6] / [1, 3, 5]."""
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out.extend(range(int(lo), int(hi or lo) + 1))
    return out


def run(exe, scenario, seed, out_root, reuse, figures=False):
    """Runs one scenario (or reuses its folder); returns (report, timing, folder). With
    `figures` the run makes its figures (figures/*.png) and its timing includes them."""
    name = os.path.splitext(os.path.basename(scenario))[0]
    folder = os.path.join(out_root, f"{name}_s{seed}")
    report_path = os.path.join(folder, "report.json")
    timing_path = os.path.join(folder, "doc_timing.json")
    done_before = os.path.exists(report_path) and os.path.exists(timing_path) and (
        not figures or os.path.isdir(os.path.join(folder, "figures")))
    if not (reuse and done_before):
        cmd = ["nice", "-n", "10", exe, "run", scenario, "--seed", str(seed), "--quiet",
               "--out", folder] + ([] if figures else ["--no-figures"])
        load = os.getloadavg()[0]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.monotonic()
        done = subprocess.run(cmd, cwd=ROOT)
        wall = time.monotonic() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if done.returncode != 0:
            sys.exit(f"doc_numbers: {' '.join(cmd)} exited {done.returncode}")
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        with open(timing_path, "w") as f:
            json.dump({"wall_s": wall, "cpu_s": cpu, "load_at_start": load,
                       "command": " ".join(cmd[3:]), "figures": figures}, f)
        print(f"doc_numbers: {name} seed {seed}: {wall:.1f} s wall, {cpu:.1f} s CPU, "
              f"load {load:.1f}", file=sys.stderr)
    with open(report_path) as f:
        report = json.load(f)
    with open(timing_path) as f:
        timing = json.load(f)
    return report, timing, folder


def num(value, digits=3):
    """A number with `digits` significant digits, '—' for none."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    text = f"{value:#.{digits}g}"  # '#' keeps trailing zeros: 31.0, not 31
    return text[:-1] if text.endswith(".") else text


def slope(value):
    return "—" if value is None else f"{value:.2f}".replace("-", "−")


def signed_cm(value):
    """Metres as signed whole centimetres ('0' for zero)."""
    cm = round(value * 100)
    return "0" if cm == 0 else f"{cm:+d}".replace("-", "−")


def pct(value):
    return "—" if value is None else f"{100 * value:.2f} %"


def stage_table(report, folder):
    rows = []
    with open(os.path.join(folder, "stages", "profile.csv"), newline="") as f:
        for r in csv.DictReader(f):
            h, t = r["height_m"], r["true_height_m"]
            if h and t:
                rows.append(float(h) - float(t))
    within = sum(abs(e) <= STAGE_TOLERANCE_M for e in rows)
    stages = report["stages"]
    median = statistics.median(abs(e) for e in rows) * 1e3
    rms = math.sqrt(sum(e * e for e in rows) / len(rows)) * 1e3
    return ["| frame | signal | rows within 2.4 mm | median error | RMS error | ground motion |",
            "| --- | --- | --- | --- | --- | --- |",
            f"| {stages['frame']} | {stages['signal']}, {stages['extraction']} | "
            f"{within} of {len(rows)} | {median:.2f} mm | {rms:.2f} mm | "
            f"{stages['motion_px']:.2f} px |"]


def survey_tables(report):
    survey = report["survey"]
    scales = survey["scales_m"]
    shown = [min(range(len(scales)), key=lambda k: abs(scales[k] - s)) for s in SCALES_SHOWN_M]
    head = " | ".join(f"{scales[k] * 1e3:.0f} mm" for k in shown)
    out = []
    for title, stat, frames in (("The typical frame (`survey.median_frame`)",
                                 survey["median_frame"], None),
                                ("The paper's frame average (`survey`)", survey,
                                 survey["frames"])):
        out += ["", f"{title}, std in mm, measured → true:", ""]
        extra = "frames | " if frames else ""
        out += [f"| class | {extra}{head} | slope measured | slope true |",
                "| --- | " + ("--- | " if frames else "") + "--- | " * len(shown) + "--- | --- |"]
        for i, cls in enumerate(survey["classes"]):
            est, tru = stat["estimated_std_m"][i], stat["true_std_m"][i]
            mm = lambda v: None if v is None else v * 1e3
            cells = " | ".join(f"{num(mm(est[k]))} → {num(mm(tru[k]))}" for k in shown)
            count = f"{frames[i]} | " if frames else ""
            out.append(f"| {cls.replace('_', ' ')} | {count}{cells} | "
                       f"{slope(stat['small_scale_log_slope'][i])} | "
                       f"{slope(stat['true_small_scale_log_slope'][i])} |")
    return out


def wrong_frames(classification):
    """'2 dirt as gravel' style summary of the confusion matrix's off-diagonal cells."""
    classes, columns = classification["classes"], classification["confusion_columns"]
    out = []
    for i, row in enumerate(classification["confusion"]):
        for j, n in enumerate(row):
            if n and columns[j] != classes[i]:
                out.append(f"{n} {classes[i]} as {columns[j]}".replace("_", " "))
    return ", ".join(out) or "none"


def survey_class_table(runs):
    out = ["| seed | roughness + colour (the scenario) | roughness alone | mean confidence | "
           "wrong frames (with colour) | least separated pair, typical frame / frame average | "
           "steepest typical-frame slope (10–30 mm) |",
           "| --- | --- | --- | --- | --- | --- | --- |"]
    for seed, report in runs:
        c, survey = report["classification"], report["survey"]
        med = survey["median_frame"]
        slopes = [(v if v is not None else -math.inf, k)
                  for k, v in zip(survey["classes"], med["small_scale_log_slope"])]
        steep, steep_class = max(slopes)
        pair = lambda st: (f"{st['least_separated_pair'].replace('_', ' ')} "
                           f"{st['least_separated_max_log_ratio']:.2f}")
        out.append(f"| {seed} | {pct(c['accuracy'])} of {c['frames_scored']} | "
                   f"{pct(c['alternative']['accuracy'])} | {c['mean_confidence']:.3f} | "
                   f"{wrong_frames(c)} | {pair(med)} / {pair(survey)} | "
                   f"{steep_class.replace('_', ' ')} {steep:.2f} |")
    return out


def crossing_tables(runs):
    out = ["| seed | **the rule** (20-frame curve) | per-frame ln fit | rule on the true curve | "
           "classes, with colour / without | dirt frames found |",
           "| --- | --- | --- | --- | --- | --- |"]
    for seed, report in runs:
        b, c = report["boundary"], report["classification"]
        edges = lambda e: " / ".join(signed_cm(v) for v in e)
        dirt = c["confusion"][c["classes"].index("dirt")]
        out.append(f"| {seed} | **{edges(b['edge_error_m'])}** | "
                   f"{edges(b['per_frame_log_fit']['edge_error_m'])} | "
                   f"{edges(b['true_curve']['edge_error_m'])} | {pct(c['accuracy'])} / "
                   f"{pct(c['alternative']['accuracy'])} | {dirt[c['classes'].index('dirt')]} "
                   f"of {sum(dirt)} |")
    worst = max(max(abs(v) for v in r["boundary"]["edge_error_m"]) for _, r in runs)
    seg = runs[0][1]["boundary"]["segment_std_m"]
    out += ["", f"Largest edge error over seeds {runs[0][0]}–{runs[-1][0]}: "
            f"{worst * 100:.0f} cm; fitted levels (seed {runs[0][0]}, `boundary.segment_std_m`): "
            + " / ".join("—" if s is None else f"{s * 1e3:.1f}" for s in seg)
            + " mm (lawn / path / lawn)."]
    return out


def timing_table(rows):
    out = ["| run | frames | wall | CPU (user + system) | load average at start |",
           "| --- | --- | --- | --- | --- |"]
    for label, report, timing in rows:
        if timing.get("figures"):
            label += " (with figures)"
        out.append(f"| {label} | {report['frames']} | {timing['wall_s']:.1f} s | "
                   f"{timing['cpu_s']:.1f} s | {timing['load_at_start']:.1f} |")
    return out


def source():
    """The commit of the working tree, and whether it has uncommitted changes."""
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                            capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                           capture_output=True, text=True).stdout.strip()
    return commit + (" (with uncommitted changes)" if dirty else "")


def tables(text):
    """The markdown tables of `text`, each as its list of lines."""
    out, current = [], []
    for line in text.splitlines() + [""]:
        if line.startswith("|"):
            current.append(line)
        elif current:
            out.append(current)
            current = []
    return out


def check_page(printed, page):
    """Names of the printed tables (run times excepted) that `page` does not hold."""
    with open(page) as f:
        page_lines = f.read().splitlines()
    missing = []
    for table in tables(printed):
        if table[0].startswith("| run | frames | wall"):
            continue  # run times: the machine's load, not the code
        n = len(table)
        if not any(page_lines[i:i + n] == table for i in range(len(page_lines) - n + 1)):
            missing.append(table[0])
    return missing


def experiments(args):
    exe = os.path.abspath(args.exe)
    started_at = source()
    scen = lambda n: os.path.join("scenarios", n + ".yaml")
    timings = []
    figs = args.figures
    stages, t, folder = run(exe, scen("stripe_stages"), 1, args.out, args.reuse, figs)
    copies = [(folder, "stripe_stages.png", "experiment_stripe_stages.png")]
    timings.append(("stripe_stages, seed 1", stages, t))
    print("## Fig. 2, the stage frame (seed 1)\n")
    print("\n".join(stage_table(stages, folder)))

    survey_runs = []
    for i, s in enumerate(seeds(args.survey_seeds)):
        report, t, folder = run(exe, scen("surface_survey"), s, args.out, args.reuse,
                                figs and i == 0)
        if i == 0:
            copies += [(folder, "surface_survey.png", "experiment_surface_survey.png"),
                       (folder, "confusion.png", "experiment_confusion.png")]
        survey_runs.append((s, report))
        timings.append((f"surface_survey, seed {s}", report, t))
    print(f"\n## Fig. 3, the survey (seed {survey_runs[0][0]})")
    print("\n".join(survey_tables(survey_runs[0][1])))
    print("\n## Surface classes on the survey\n")
    print("\n".join(survey_class_table(survey_runs)))

    crossing_runs = []
    for i, s in enumerate(seeds(args.crossing_seeds)):
        report, t, folder = run(exe, scen("dirt_path_crossing"), s, args.out, args.reuse,
                                figs and i == 0)
        if i == 0:
            copies.append((folder, "edge_crossing.png", "experiment_edge_crossing.png"))
        crossing_runs.append((s, report))
        timings.append((f"dirt_path_crossing, seed {s}", report, t))
    print("\n## Fig. 4, the crossing: edge errors in cm (first / second edge) and classes\n")
    print("\n".join(crossing_tables(crossing_runs)))

    if figs:
        # The page's figures are those of the first seed of each experiment.
        for folder, name, target in copies:
            shutil.copyfile(os.path.join(folder, "figures", name),
                            os.path.join(ROOT, "docs", "figures", target))
            print(f"doc_numbers: docs/figures/{target} from {folder}", file=sys.stderr)

    print("\n## Run times (`--quiet`, `--no-figures` unless marked, under `nice -n 10`)\n")
    print("\n".join(timing_table(timings)))
    print(f"\nSource tree: commit {started_at} when the script started (the executable: "
          f"{exe}); runs in {args.out}.")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="what", required=True)
    e = sub.add_parser("experiments", help="docs/experiments.md: Fig. 2-4, classes, run times")
    e.add_argument("--out", default="out/doc_numbers", help="folder of the runs")
    e.add_argument("--exe", default=os.path.join(ROOT, "build", "app", "roughscan"))
    e.add_argument("--reuse", action="store_true", help="do not rerun finished runs")
    e.add_argument("--crossing-seeds", default="1-6")
    e.add_argument("--survey-seeds", default="1-3")
    e.add_argument("--figures", action="store_true",
                   help="the first seed of each experiment also makes its figures, copied to "
                        "docs/figures/experiment_*.png")
    e.add_argument("--check", metavar="PAGE", help="exit 1 when PAGE lacks a printed table")
    args = parser.parse_args()
    if not os.path.isfile(args.exe):
        sys.exit(f"doc_numbers: {args.exe}: no such executable (cmake --build build --target "
                 "roughscan)")
    args.out = os.path.abspath(args.out)
    if not args.check:
        experiments(args)
        return
    import contextlib
    import io
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        experiments(args)
    print(buffer.getvalue(), end="")
    missing = check_page(buffer.getvalue(), args.check)
    for header in missing:
        print(f"doc_numbers: {args.check}: the table headed '{header}' differs from the runs",
              file=sys.stderr)
    if missing:
        sys.exit(1)
    print(f"doc_numbers: {args.check} holds every table of the runs", file=sys.stderr)


if __name__ == "__main__":
    main()
