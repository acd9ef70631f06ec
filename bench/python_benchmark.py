#!/usr/bin/env python3
"""The Python module (docs/python.md) against its baselines, in one process:

1. roughscan.analyze on a profile of --samples samples against the numpy reference of
   bench/analyze_vs_numpy.py (the least-squares detrended variance of docs/design.md §5 with
   cumulative sums), both on the same in-memory arrays; the two must agree to 1e-6. Goal:
   roughscan >= 10x faster.
2. Two threads each analysing that profile at once against one thread alone and against
   two calls in a row, wall and CPU time (the GIL is released during analyze: on 2 free
   cores two at once take the wall time of one, with the GIL held that of two in a row).
3. Pipeline.step called from Python on 320 x 240 simulator frames (quickstart) against the
   same Steps on the same frames looped in C++ (Pipeline._time_steps), and beside it the
   C++ benchmark bench/pipeline_benchmark (BM_PipelineFrame/width:320/subpixel:1, synthetic frames). Goal:
   the Python call costs <= 10 % more than the C++ loop.
Times are medians of --repeats; the load average is printed (a shared machine is noisy).
Usage (Debian's interpreter, the module on PYTHONPATH):
  PYTHONPATH=build/python /usr/bin/python3 bench/python_benchmark.py \
      [--pipeline-benchmark build/bench/pipeline_benchmark] [--dry-run]
--dry-run: small sizes, one repeat; checks agreement only (ctest python_benchmark_dry_run).
"""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

import roughscan

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from analyze_vs_numpy import SCALES_M, numpy_variance  # noqa: E402


def median_time(fn, repeats, clock=time.perf_counter):
    times = []
    for _ in range(repeats):
        t0 = clock()
        fn()
        times.append(clock() - t0)
    return statistics.median(times)


def bench_analyze(n, repeats):
    """roughscan.analyze vs numpy on n samples; returns the speed ratio."""
    rng = np.random.default_rng(20261217)
    x = np.arange(n) * 1e-3
    z = np.cumsum(rng.normal(0.0, 1e-4, n))
    doc = roughscan.analyze(x, z, scales_m=SCALES_M)
    ref = numpy_variance(x, z, SCALES_M)
    rel = max(abs(a / b - 1.0) for a, b in zip(doc["variance_m2"], ref) if b > 0)
    if not rel < 1e-6:
        sys.exit(f"python_benchmark: roughscan.analyze and numpy differ by {rel:.2e} at {n} samples")
    t_rs = median_time(lambda: roughscan.analyze(x, z, scales_m=SCALES_M), repeats)
    t_np = median_time(lambda: numpy_variance(x, z, SCALES_M), repeats)
    c_rs = median_time(lambda: roughscan.analyze(x, z, scales_m=SCALES_M), repeats, time.process_time)
    c_np = median_time(lambda: numpy_variance(x, z, SCALES_M), repeats, time.process_time)
    print(f"analyze {n} samples: roughscan {t_rs * 1e3:.1f} ms, numpy {t_np * 1e3:.1f} ms wall, "
          f"ratio {t_np / t_rs:.1f}x (goal >= 10x); CPU {c_rs * 1e3:.1f} vs {c_np * 1e3:.1f} ms, "
          f"ratio {c_np / c_rs:.1f}x; max rel diff {rel:.1e}")

    # Two threads at once against one thread and against two calls one after the other,
    # interleaved in the same sitting, wall and CPU (all threads of the process). With the
    # GIL released and 2 free cores, two at once take the wall time of one (ratio 1) and
    # the CPU time of two; with the GIL held they would take the wall time of two in a row.
    # Each thread is started afresh (its first call allocates its kernel's working arrays),
    # so every variant pays that once per thread.
    def threads(count):
        ts = [threading.Thread(target=lambda: roughscan.analyze(x, z, scales_m=SCALES_M))
              for _ in range(count)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()

    def sequential():
        threads(1)
        threads(1)

    variants = {"one thread": lambda: threads(1), "two in a row": sequential,
                "two at once": lambda: threads(2)}
    wall = {k: [] for k in variants}
    cpu = {k: [] for k in variants}
    for _ in range(repeats):
        for name, fn in variants.items():
            t0, c0 = time.perf_counter(), time.process_time()
            fn()
            wall[name].append(time.perf_counter() - t0)
            cpu[name].append(time.process_time() - c0)
    w = {k: statistics.median(v) for k, v in wall.items()}
    c = {k: statistics.median(v) for k, v in cpu.items()}
    print(f"analyze threads (load {os.getloadavg()[0]:.1f}): " + "; ".join(
        f"{k} {w[k] * 1e3:.1f} ms wall, {c[k] * 1e3:.1f} ms CPU" for k in variants))
    print(f"  two at once / one thread: wall {w['two at once'] / w['one thread']:.2f} "
          f"(1 = two cores in parallel, 2 = serialised); two at once / two in a row: wall "
          f"{w['two at once'] / w['two in a row']:.2f}, CPU "
          f"{c['two at once'] / c['two in a row']:.2f}")
    return t_np / t_rs


def cpp_benchmark(path):
    """Per-frame real and CPU time (s) of BM_PipelineFrame/width:320/subpixel:1 from bench/pipeline_benchmark."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "bench.json")
        subprocess.run([path, "--benchmark_filter=BM_PipelineFrame/width:320/subpixel:1$", "--benchmark_out=" + out,
                        "--benchmark_out_format=json", "--benchmark_min_time=0.5"],
                       check=True, capture_output=True, text=True)
        with open(out) as f:
            b = json.load(f)["benchmarks"][0]
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3}[b["time_unit"]]
    return b["real_time"] * scale, b["cpu_time"] * scale


def bench_step(steps, repeats, pipeline_benchmark):
    """Pipeline.step from Python vs the C++ loop on the same frames; returns the overhead."""
    scenario = roughscan.Scenario.load(HERE.parent / "scenarios" / "quickstart.yaml",
                                       {"terrain.size_m": [0.8, 0.5], "frames": 8})
    sim = roughscan.Simulator(scenario)
    frames = [sim.capture() for _ in range(4)]
    pipeline = roughscan.Pipeline(scenario)
    for f in frames:
        pipeline.step(f)

    def python_loop():
        for i in range(steps):
            pipeline.step(frames[i % 4])

    # Interleaved, so both see the same load.
    t_py, t_cpp = [], []
    for _ in range(repeats):
        t_py.append(median_time(python_loop, 1) / steps)
        t_cpp.append(pipeline._time_steps(frames, steps) / steps)
    py, cpp = statistics.median(t_py), statistics.median(t_cpp)
    print(f"Pipeline.step 320x240: Python {py * 1e6:.1f} us, C++ loop {cpp * 1e6:.1f} us per frame, "
          f"overhead {100 * (py / cpp - 1):+.1f} % (goal <= 10 %)")
    if pipeline_benchmark:
        real, cpu = cpp_benchmark(pipeline_benchmark)
        print(f"bench/pipeline_benchmark BM_PipelineFrame/width:320/subpixel:1 (synthetic frames): real "
              f"{real * 1e6:.1f} us, CPU {cpu * 1e6:.1f} us per frame; Python step / real "
              f"{py / real:.2f}")
    return py / cpp - 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--samples", type=float, default=1e6)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--pipeline-benchmark", default="", help="path of bench/pipeline_benchmark")
    ap.add_argument("--dry-run", action="store_true", help="small sizes, one repeat")
    args = ap.parse_args()
    if args.dry_run:
        args.samples, args.steps, args.repeats = 20000, 20, 1
    print(f"load average {os.getloadavg()[0]:.1f}; medians of {args.repeats} runs")
    bench_analyze(int(args.samples), args.repeats)
    bench_step(args.steps, args.repeats, None if args.dry_run else args.pipeline_benchmark)
    print(f"load average at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
