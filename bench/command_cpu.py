#!/usr/bin/env python3
"""CPU and wall time of whole commands (a process each), for start-up costs such as the
`roughscan` dispatcher's exec of roughscan-full (docs/roughness.md, "`roughscan analyze` on
long profiles").

Each LABEL=COMMAND is run --repeats times, stdout and stderr to /dev/null, the commands
alternating within each repeat and their order rotating from one repeat to the next (repeat
r starts with command r mod k), so that a change of load on a shared machine falls on all of
them alike. Prints the medians of wall time and of CPU time (user + system of the command and
its children, from getrusage) and each command's CPU as a ratio to the first one's. A command
that exits non-zero stops the script (exit 1, naming it). COMMAND is split on blanks.
Usage:
  /usr/bin/python3 bench/command_cpu.py [--repeats 40] [--cwd DIR] LABEL=COMMAND...
e.g.
  /usr/bin/python3 bench/command_cpu.py "old=/old/build/app/roughscan --version" \\
      "new=build/app/roughscan --version"
"""
import argparse
import os
import resource
import statistics
import subprocess
import sys
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=40)
    ap.add_argument("--cwd", default=None, help="folder the commands run in")
    ap.add_argument("commands", nargs="+", metavar="LABEL=COMMAND")
    args = ap.parse_args()
    commands = []
    for entry in args.commands:
        label, _, command = entry.partition("=")
        if not command.split():
            sys.exit(f"command_cpu: '{entry}': expected LABEL=COMMAND")
        commands.append((label, command.split()))
    print(f"load average {' '.join(f'{v:.1f}' for v in os.getloadavg())}; medians of "
          f"{args.repeats} runs, the commands alternating, their order rotating")
    walls = {label: [] for label, _ in commands}
    cpus = {label: [] for label, _ in commands}
    for r in range(args.repeats):
        shift = r % len(commands)
        for label, argv in commands[shift:] + commands[:shift]:
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            done = subprocess.run(argv, cwd=args.cwd, stdin=subprocess.DEVNULL,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            wall = time.perf_counter() - t0
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            if done.returncode != 0:
                sys.exit(f"command_cpu: {label}: {' '.join(argv)} exited {done.returncode}")
            walls[label].append(wall)
            cpus[label].append(after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime)
    width = max(len(label) for label, _ in commands)
    first = statistics.median(cpus[commands[0][0]])
    print(f"{'command':>{width}} {'wall ms':>9} {'CPU ms':>9} {'CPU / first':>11}")
    for label, _ in commands:
        cpu = statistics.median(cpus[label])
        ratio = f"{cpu / first:>10.3f}x" if first > 0 else f"{'-':>11}"
        print(f"{label:>{width}} {statistics.median(walls[label]) * 1e3:>9.1f} {cpu * 1e3:>9.1f} "
              f"{ratio}")
    print(f"load average at the end {' '.join(f'{v:.1f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()
