#!/usr/bin/env python3
"""Dumps measured profiles with their truth for the noise-floor study (docs/roughness.md,
"How the floor is measured"): per measured frame the first stripe's lateral positions x,
measured heights z and the true surface h at x (sim::Simulator::TrueProfile), into one
.npz per run (arrays x_<i>, z_<i>, h_<i>). Surfaces: `coarse` (scripts/coarse_fbm_heightmap.py,
std 2 cm, on 1 cm cells), `quickstart` (the scenario's own fBm), or a shipped class name
(follow_terrain off, as in "the 10 % check").

    PYTHONPATH=build/python /usr/bin/python3 scripts/noise_profiles_dump.py \
        --surface coarse --seed 11 --frames 100 out/prof_coarse_s11.npz
"""
import argparse
import os
import pathlib
import subprocess
import sys
import tempfile

import numpy as np

import roughscan

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--surface", default="coarse")
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--frames", type=int, default=100)
    ap.add_argument("out")
    args = ap.parse_args()
    overrides = {"seed": args.seed, "frames": args.frames}
    with tempfile.TemporaryDirectory() as tmp:
        if args.surface == "coarse":
            pfm = os.path.join(tmp, f"coarse_s{args.seed}.pfm")
            subprocess.run([sys.executable, str(ROOT / "scripts" / "coarse_fbm_heightmap.py"),
                            "--seed", str(args.seed), "--std-m", "0.02", pfm], check=True)
            overrides.update({"terrain.base.type": "heightmap", "terrain.base.file": pfm,
                              "terrain.base.cell_m": 0.01})
        elif args.surface != "quickstart":
            overrides.update({"terrain.base.type": args.surface, "platform.follow_terrain": False})
        scenario = roughscan.Scenario.load(ROOT / "scenarios" / "quickstart.yaml", overrides)
        sim = roughscan.Simulator(scenario)
        pipeline = roughscan.Pipeline(scenario)
        arrays = {}
        count = 0
        for _ in range(args.frames):
            frame = sim.capture()
            if frame is None:
                break
            result = pipeline.step(frame)
            if not result.has_measurement or not result.profiles:
                continue
            p = result.profiles[0]
            x, z = np.asarray(p.lateral_m, float), np.asarray(p.height_m, float)
            h = np.full_like(z, np.nan)
            ok = np.isfinite(x)
            h[ok] = sim.true_profile(0, x[ok])
            arrays[f"x_{count}"], arrays[f"z_{count}"], arrays[f"h_{count}"] = x, z, h
            count += 1
    np.savez_compressed(args.out, frames=count, **arrays)
    print(f"{args.out}: {count} profiles")


if __name__ == "__main__":
    main()
