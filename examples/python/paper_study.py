#!/usr/bin/env python3
"""The paper's simulated calibration campaign (Sec. 4-5, Figs 2-6) in a few lines.

    python3 examples/python/paper_study.py [--trials 30] [--out study.json]

Same seed, same numbers as `kincal study --model irb140-paper --seed 1`.
"""
import argparse
import json

import kincal

parser = argparse.ArgumentParser()
parser.add_argument("--trials", type=int, default=30, help="calibrations per point count")
parser.add_argument("--no-planning", action="store_true", help="skip Fig. 6 (planned poses)")
parser.add_argument("--out", default="", help="also write the study's JSON here")
args = parser.parse_args()

model = kincal.load_model("irb140-paper")
study = kincal.study(model, seed=1, trials=args.trials, planning=not args.no_planning,
                     progress=lambda done, total: print(f"\rsweep {done}/{total}", end="",
                                                        flush=True))
print()
print(study.summary)
print(f"mean error at the 30 points: {study.errors_before_mm.mean():.3f} mm before, "
      f"{study.errors_after_mm.mean():.3f} mm after calibration")
if args.out:
    with open(args.out, "w") as f:
        json.dump(study.to_dict(), f, indent=2)
