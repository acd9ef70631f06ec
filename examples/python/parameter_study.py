#!/usr/bin/env python3
"""A small parameter study into a pandas DataFrame: laser power x stripe extraction on the
quickstart ground, each run scored against the simulator's truth by roughscan.run.

  PYTHONPATH=build/python /usr/bin/python3 examples/python/parameter_study.py [--frames 30] [--out study.csv]
      [--powers-mw 0.5,1,2] [--extractions max,gaussian,flanks] [--terrain-size-m LENGTH,WIDTH]
"""
import argparse
import itertools
import pathlib

import pandas as pd

import roughscan

POWERS_MW = [0.5, 1.0, 2.0]
EXTRACTIONS = ["max", "gaussian", "flanks"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--out", default="study.csv")
    ap.add_argument("--powers-mw", default=",".join(map(str, POWERS_MW)))
    ap.add_argument("--extractions", default=",".join(EXTRACTIONS))
    ap.add_argument("--terrain-size-m", default="",
                    help="LENGTH,WIDTH of the ground (default: the quickstart's)")
    args = ap.parse_args()
    scenario = pathlib.Path(__file__).resolve().parents[2] / "scenarios" / "quickstart.yaml"
    powers = [float(v) for v in args.powers_mw.split(",")]
    extractions = args.extractions.split(",")
    rows = []
    for power, extraction in itertools.product(powers, extractions):
        overrides = {"sensor.laser.power_mw": power, "processing.extraction": extraction,
                     "frames": args.frames}
        if args.terrain_size_m:
            overrides["terrain.size_m"] = [float(v) for v in args.terrain_size_m.split(",")]
        report = roughscan.run(scenario, overrides)
        scales = report["scales_m"]
        rel = report["roughness"]["relative_error"]  # against the ground truth (issue 21)
        for w, e in zip(scales, rel):
            rows.append({"power_mw": power, "extraction": extraction, "scale_m": w,
                         "relative_error": e,
                         "detected_fraction": report["profile"]["detected_fraction"],
                         "height_rmse_m": report["profile"]["height_rmse_m"]})
    df = pd.DataFrame(rows)
    df.to_csv(args.out, index=False)
    # One line per setting: the error at 20 mm and the detection rate.
    table = df[df.scale_m == 0.02].pivot(index="power_mw", columns="extraction", values="relative_error")
    print("relative error of the std at 20 mm:")
    print(table.to_string(float_format=lambda v: f"{v:+.1%}"))
    print(f"wrote {args.out} ({len(df)} rows)")


if __name__ == "__main__":
    main()
