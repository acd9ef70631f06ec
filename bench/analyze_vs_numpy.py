#!/usr/bin/env python3
"""`roughscan analyze` against the same computation in numpy, in one run.

Generates a seeded random-walk profile (uniform spacing, no missing samples) of each size,
writes it as the verb's CSV, then times, as medians of --repeats runs:
  - roughscan: `roughscan analyze PROFILE.csv --scales-m ...` as a process (read + compute
    + noise floor and intervals + JSON), wall time; `roughscan` is the dispatcher that runs
    `analyze` itself (app/dispatch.hpp), so this is the command as users type it;
  - roughscan-analyze: the same verb as the lean executable (links core/measure only), when
    --lean-exe exists;
  - numpy: np.loadtxt of the same file and the least-squares detrended variance of
    docs/design.md §5 with cumulative sums (vectorised over window starts, one pass per
    scale), in this interpreter; its compute part alone is timed as well.
The sides alternate within each repeat, so that a change of load on a shared machine falls on
all of them alike, and their order rotates from one repeat to the next (repeat r starts with
side r mod k): whichever process runs right after numpy has been seen to pay up to 0.1 s more
at 1e7 samples, so no side is always the one after it. It checks that both give the same std
per scale (relative difference printed) and prints wall and CPU time (medians) and the
ratios numpy / roughscan (goal >= 10x). --also LABEL=PATH times one more executable in the
same sitting (e.g. an older build; a PATH ending in "roughscan" gets the verb "analyze").
Usage (Debian's interpreter has numpy):
  /usr/bin/python3 bench/analyze_vs_numpy.py [--exe build/app/roughscan]
      [--lean-exe build/app/roughscan-analyze] [--samples 1e6,1e7] [--repeats 5]
      [--also old=/path/to/roughscan-analyze]
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

SCALES_M = [0.01, 0.02, 0.03, 0.05, 0.075, 0.1, 0.14, 0.18]  # the processing default


def write_profile(path, n, dx_m, seed):
    """A random walk (Brownian profile, 0.1 mm steps) as CSV x_m,z_m, written in blocks."""
    rng = np.random.default_rng(seed)
    z = np.cumsum(rng.normal(0.0, 1e-4, n))
    x = np.arange(n) * dx_m
    with open(path, "w") as f:
        f.write("x_m,z_m\n")
        block = 1_000_000
        for s in range(0, n, block):
            e = min(n, s + block)
            f.write("\n".join(f"{a:.6f},{b:.9e}" for a, b in zip(x[s:e], z[s:e])))
            f.write("\n")


def numpy_variance(x, z, scales_m, chunk=1 << 16):
    """docs/design.md §5 with least squares, for a profile with no missing samples and
    uniform spacing: per window start i over n samples, with local abscissa j = 0..n-1,
    v_i = (Szz - Sz^2/n - (Sjz - Sj Sz/n)^2 / (Sjj - Sj^2/n)) / n; the scale's variance is
    the mean of v_i. Window sums come from cumulative sums of z, z^2 and k z, taken per
    block of `chunk` window starts with k and z re-centred on the block (global sums over
    1e7 samples would lose the small differences to rounding)."""
    dx = float(np.median(np.abs(np.diff(x))))
    out = []
    for w in scales_m:
        n = int(round(w / dx))
        if n < 3 or n > len(z):
            out.append(float("nan"))
            continue
        starts = len(z) - n + 1
        sj = n * (n - 1) / 2.0
        sjj = (n - 1) * n * (2 * n - 1) / 6.0
        total = 0.0
        for s in range(0, starts, chunk):
            m = min(chunk, starts - s)
            seg = z[s:s + m + n - 1]
            seg = seg - seg.mean()
            k = np.arange(len(seg), dtype=np.float64)
            c_z = np.concatenate(([0.0], np.cumsum(seg)))
            c_zz = np.concatenate(([0.0], np.cumsum(seg * seg)))
            c_kz = np.concatenate(([0.0], np.cumsum(k * seg)))
            i = np.arange(m)
            sz = c_z[i + n] - c_z[i]
            szz = c_zz[i + n] - c_zz[i]
            sjz = (c_kz[i + n] - c_kz[i]) - i * sz  # sum over the window of (k - i) z_k
            v = (szz - sz * sz / n - (sjz - sj * sz / n) ** 2 / (sjj - sj * sj / n)) / n
            total += float(np.sum(v))
        out.append(total / starts)
    return out


def cpu_now():
    """CPU time (user + system) of this process and of its waited-for children."""
    s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime


def timed(fn):
    """Wall and CPU time of one call, and its result."""
    t0, c0 = time.perf_counter(), cpu_now()
    result = fn()
    return time.perf_counter() - t0, cpu_now() - c0, result


def median_times(fns, repeats):
    """For each of `fns` (name -> function), the medians of wall and CPU time over `repeats`
    calls and the last result; the functions alternate within each repeat, repeat r starting
    with function r mod len(fns)."""
    samples = {name: ([], [], None) for name in fns}
    names = list(fns)
    for r in range(repeats):
        for name in names[r % len(names):] + names[:r % len(names)]:
            fn = fns[name]
            wall, cpu, result = timed(fn)
            walls, cpus, _ = samples[name]
            walls.append(wall)
            cpus.append(cpu)
            samples[name] = (walls, cpus, result)
    return {name: (statistics.median(w), statistics.median(c), r)
            for name, (w, c, r) in samples.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--exe", default="build/app/roughscan")
    ap.add_argument("--lean-exe", default="build/app/roughscan-analyze")
    ap.add_argument("--samples", default="1e6,1e7", help="profile sizes, comma separated")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--dx-m", type=float, default=0.001)
    ap.add_argument("--also", action="append", default=[], metavar="LABEL=PATH",
                    help="one more executable timed in the same sitting")
    args = ap.parse_args()
    if not os.access(args.exe, os.X_OK):
        sys.exit(f"analyze_vs_numpy: {args.exe}: not an executable (build the roughscan target)")
    scales = ",".join(str(s) for s in SCALES_M)
    print(f"load average {' '.join(f'{v:.1f}' for v in os.getloadavg())}; medians of "
          f"{args.repeats} runs, the sides alternating, their order rotating")
    commands = {"roughscan analyze": (args.exe, "analyze")}
    if os.access(args.lean_exe, os.X_OK):
        commands["roughscan-analyze"] = (args.lean_exe,)
    for entry in args.also:
        label, _, path = entry.partition("=")
        if not os.access(path, os.X_OK):
            sys.exit(f"analyze_vs_numpy: --also {entry}: not an executable")
        commands[label] = (path, "analyze") if path.endswith("roughscan") else (path,)
    print("wall and CPU (user + system, the process's and its children's) seconds; ratio = numpy / "
          "roughscan")
    width = max([18] + [len(name) for name in commands])
    print(f"{'samples':>10} {'what':>{width}} {'wall s':>8} {'CPU s':>8} {'wall ratio':>10} "
          f"{'CPU ratio':>9}")
    with tempfile.TemporaryDirectory() as tmp:
        for n in (int(float(s)) for s in args.samples.split(",")):
            path = os.path.join(tmp, f"profile_{n}.csv")
            write_profile(path, n, args.dx_m, seed=20261217)

            def run_roughscan(command):
                out = subprocess.run([*command, path, "--scales-m", scales],
                                     check=True, capture_output=True, text=True).stdout
                return json.loads(out)

            def run_numpy():
                data = np.loadtxt(path, delimiter=",", skiprows=1)
                return numpy_variance(data[:, 0], data[:, 1], SCALES_M)

            # The executables alternate among themselves; numpy is timed in a loop of its
            # own after them. A process started right after numpy's 1e7-row load paid up to
            # 0.25 s more system time (the kernel reclaiming the memory numpy had just freed),
            # whatever it was, so numpy within the rotation charged that to whichever
            # executable followed it.
            fns = {}
            for name, command in commands.items():
                fns[name] = lambda command=command: run_roughscan(command)
            times = median_times(fns, args.repeats)
            times.update(median_times({"numpy": run_numpy}, args.repeats))
            t_np, c_np, var_np = times["numpy"]
            data = np.loadtxt(path, delimiter=",", skiprows=1)
            t_npc, c_npc, _ = median_times(
                {"var": lambda: numpy_variance(data[:, 0], data[:, 1], SCALES_M)},
                args.repeats)["var"]
            rel = 0.0
            for name in commands:
                wall, cpu, doc = times[name]
                var_rs = [v if v is not None else float("nan") for v in doc["variance_m2"]]
                rel = max([rel] + [abs(a / b - 1.0) for a, b in zip(var_rs, var_np) if b > 0])
                print(f"{n:>10} {name:>{width}} {wall:>8.3f} {cpu:>8.3f} {t_np / wall:>9.1f}x "
                      f"{c_np / cpu:>8.1f}x")
            print(f"{n:>10} {'numpy (load+var)':>{width}} {t_np:>8.3f} {c_np:>8.3f}")
            print(f"{n:>10} {'numpy var only':>{width}} {t_npc:>8.3f} {c_npc:>8.3f}")
            print(f"{n:>10} max relative difference of the variances: {rel:.2e}")
            if not rel < 1e-6:
                sys.exit(f"analyze_vs_numpy: roughscan and numpy differ by {rel:.2e} (relative) "
                         f"at {n} samples")
    print(f"load average at the end {' '.join(f'{v:.1f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()
