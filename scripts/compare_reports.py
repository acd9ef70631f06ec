#!/usr/bin/python3
"""Diffs two roughscan report.json files, ignoring timing keys.

Usage: compare_reports.py BEFORE.json AFTER.json [--ignore KEY]... [--rel-tol R]
                          [--replace OLD NEW]...

Prints one line per difference, "path: before -> after", and a last line with the count;
exits 0 when the reports are identical apart from the ignored keys, 1 when they differ, 2
for bad input. Ignored by default: any key named `timing`, any key ending in `_ms`,
`_ms_median`, `_ms_per_frame_median` or `_s_wall`, and `roughscan_version` (the
build's version string). With --rel-tol, numbers within that relative tolerance are equal
(default 0: bit-identical, as JSON prints them). --replace OLD NEW rewrites OLD to NEW in
the strings of BEFORE first (two checkouts: --replace /work/baseline /work/wt/loop).
"""
import argparse
import json
import math
import sys

TIMING_SUFFIXES = ("_ms", "_ms_median", "_ms_per_frame_median", "_s_wall")
DEFAULT_IGNORED = {"timing", "roughscan_version"}


def ignored(key, extra):
    return key in DEFAULT_IGNORED or key in extra or key.endswith(TIMING_SUFFIXES)


def same_number(a, b, rel_tol):
    if isinstance(a, bool) or isinstance(b, bool):
        return a == b
    if a is None or b is None:
        return a is b
    if math.isnan(a) and math.isnan(b):
        return True
    if rel_tol == 0:
        return a == b
    return math.isclose(a, b, rel_tol=rel_tol, abs_tol=0.0)


def replace_strings(value, replacements):
    """`value` with every (old, new) of `replacements` applied to each string in it."""
    if isinstance(value, dict):
        return {k: replace_strings(v, replacements) for k, v in value.items()}
    if isinstance(value, list):
        return [replace_strings(v, replacements) for v in value]
    if isinstance(value, str):
        for old, new in replacements:
            value = value.replace(old, new)
    return value


def diff(a, b, path, extra, rel_tol, out):
    """Appends "path: a -> b" for every difference between a and b."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if ignored(k, extra):
                continue
            p = f"{path}.{k}" if path else k
            if k not in a:
                out.append(f"{p}: (missing) -> {json.dumps(b[k])[:120]}")
            elif k not in b:
                out.append(f"{p}: {json.dumps(a[k])[:120]} -> (missing)")
            else:
                diff(a[k], b[k], p, extra, rel_tol, out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} items -> {len(b)} items")
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{path}[{i}]", extra, rel_tol, out)
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)):
        if not same_number(a, b, rel_tol):
            out.append(f"{path}: {a!r} -> {b!r}")
    elif a != b:
        out.append(f"{path}: {json.dumps(a)[:120]} -> {json.dumps(b)[:120]}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before")
    parser.add_argument("after")
    parser.add_argument("--ignore", action="append", default=[], help="another key to ignore")
    parser.add_argument("--rel-tol", type=float, default=0.0)
    parser.add_argument("--replace", nargs=2, action="append", default=[],
                        metavar=("OLD", "NEW"), help="rewrite OLD to NEW in BEFORE's strings")
    args = parser.parse_args()
    reports = []
    for name in (args.before, args.after):
        try:
            with open(name) as f:
                reports.append(json.load(f))
        except (OSError, ValueError) as e:
            print(f"compare_reports: {name}: {e}", file=sys.stderr)
            return 2
    reports[0] = replace_strings(reports[0], args.replace)
    out = []
    diff(reports[0], reports[1], "", set(args.ignore), args.rel_tol, out)
    for line in out:
        print(line)
    print(f"{len(out)} difference(s) ignoring timing keys")
    return 1 if out else 0


if __name__ == "__main__":
    sys.exit(main())
