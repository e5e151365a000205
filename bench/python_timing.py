#!/usr/bin/env python3
"""What the paper's calibration costs through Python, against the C++ benchmark.

    python3 bench/python_timing.py [--build build] [--rounds 5]

The problem is the C++ benchmark's `calibration/irb140-paper/30/kincal` (bench/
kincal_benchmarks.cpp): the paper's model with errors of +-1 mm and +-0.0005 rad drawn from
seed 20191020 + 30, 30 random poses, noise uniform in [0, 1] mm; kincal.simulate with that seed
draws the same. The benchmark times the identification Jacobian, the identifiability analysis
and Levenberg-Marquardt; the Python call doing that same work is

    kincal.calibrate(model, data, register="none", cross_validate="none", reanalyze=False)

(the program's other steps, frames in closed form, the second analysis at the estimate and
cross-validation, are switched off; the reports are computed only when asked for). Python's
`timeit` takes the best of 5 repeats of 200 calls; the C++ side the best of 5 Google Benchmark
repetitions, run in the same rounds (alternating) so that both see the same machine load; the
best of all rounds is compared (on a shared machine the minimum is what the code costs, the rest
is other load). The target: Python <= 1.2 x C++ + 20 us. Also timed: a call that does no work (the fixed cost of
crossing into the module) and model.fk on one pose.
"""

import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import timeit

REPO = pathlib.Path(__file__).resolve().parents[1]


def cpp_best_seconds(bench):
    """The fastest of 5 Google Benchmark repetitions (each the mean of many calls)."""
    out = subprocess.run(
        [str(bench), "--benchmark_filter=^calibration/irb140-paper/30/kincal$",
         "--benchmark_repetitions=5", "--benchmark_format=json"],
        capture_output=True, text=True, check=True).stdout
    times = [b["real_time"] * {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b["time_unit"]]
             for b in json.loads(out)["benchmarks"] if b.get("run_type") == "iteration"]
    if not times:
        raise RuntimeError("no repetition in the benchmark's output")
    return min(times)


def best_per_call(statement, number, repeat=5):
    return min(timeit.repeat(statement, number=number, repeat=repeat)) / number


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default="build", help="build folder (default: build)")
    parser.add_argument("--rounds", type=int, default=5, help="alternating rounds (default: 5)")
    args = parser.parse_args()
    build = (REPO / args.build).resolve()
    sys.path.insert(0, str(build / "python"))
    import warnings
    warnings.simplefilter("ignore", UserWarning)
    import kincal

    model = kincal.load_model("irb140-paper")
    data = kincal.simulate(model, poses=30, seed=20191020 + 30).measurements
    options = dict(register="none", cross_validate="none", reanalyze=False)
    result = kincal.calibrate(model, data, **options)
    assert result.usable, result.message
    bench = build / "bench" / "kincal_bench"
    if not bench.is_file():
        sys.exit(f"{bench} not found: build it (cmake --build {args.build} --target kincal_bench)")

    python_s, cpp_s = [], []
    for _ in range(args.rounds):
        python_s.append(best_per_call(lambda: kincal.calibrate(model, data, **options), 200))
        cpp_s.append(cpp_best_seconds(bench))
    empty = kincal.Measurements([[0.0] * 6], [[0.0, 0.0, 0.0]])
    crossing_s = best_per_call(lambda: len(empty), 200000)
    fk_s = best_per_call(lambda: model.fk([0.1] * 6), 50000)

    py = min(python_s)
    cpp = min(cpp_s)
    pair_ratio = statistics.median(p / c for p, c in zip(python_s, cpp_s))
    overhead = py - cpp
    limit = 1.2 * cpp + 20e-6
    print(f"paper's calibration (24 of 30 parameters, 30 poses, {result.iterations} iterations)")
    print(f"  C++ benchmark, best of {args.rounds} rounds:  {cpp * 1e6:8.1f} us")
    print(f"  Python kincal.calibrate, best of {args.rounds} rounds: {py * 1e6:8.1f} us")
    print(f"  ratio {py / cpp:.3f} (median ratio within a round {pair_ratio:.3f}), "
          f"difference {overhead * 1e6:+.1f} us; "
          f"target <= 1.2 x C++ + 20 us = {limit * 1e6:.1f} us: "
          f"{'met' if py <= limit else 'MISSED'}")
    print(f"  per round, Python: {', '.join(f'{t * 1e6:.1f}' for t in python_s)} us; "
          f"C++: {', '.join(f'{t * 1e6:.1f}' for t in cpp_s)} us")
    print(f"a call into the module that does no work (len(Measurements)): {crossing_s * 1e9:.0f} ns")
    print(f"model.fk of one pose from a list, returning a (4, 4) array: {fk_s * 1e6:.2f} us")
    return 0 if py <= limit else 1


if __name__ == "__main__":
    sys.exit(main())
