#!/usr/bin/env bash
# Builds the benchmark suite, runs it with repetitions and writes the table of
# docs/performance.md (between its benchmark-table markers) from the medians.
#
#   scripts/run-benchmarks.sh                          # 10 repetitions, build in build-bench/
#   KINCAL_BENCH_REPETITIONS=20 scripts/run-benchmarks.sh
#   scripts/run-benchmarks.sh --benchmark_filter=solve # extra arguments go to kincal_bench;
#                                                      # the table is then only printed
#
# Environment: KINCAL_BENCH_BUILD_DIR (default build-bench), KINCAL_BENCH_REPETITIONS (10),
# KINCAL_BENCH_JOBS (2, the build's parallelism). The raw results stay in
# $KINCAL_BENCH_BUILD_DIR/benchmarks.json. Timings are only as quiet as the machine: run it when
# nothing else is building.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${KINCAL_BENCH_BUILD_DIR:-$root/build-bench}"
repetitions="${KINCAL_BENCH_REPETITIONS:-10}"
jobs="${KINCAL_BENCH_JOBS:-2}"

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DKINCAL_BUILD_BENCHMARKS=ON \
  -DKINCAL_WITH_CERES=ON > /dev/null
cmake --build "$build" --target kincal_bench -j "$jobs"

json="$build/benchmarks.json"
"$build/bench/kincal_bench" --benchmark_repetitions="$repetitions" \
  --benchmark_report_aggregates_only=true --benchmark_out="$json" \
  --benchmark_out_format=json "$@"

update_docs=1
if [ "$#" -gt 0 ]; then update_docs=0; fi

python3 - "$json" "$root/docs/performance.md" "$update_docs" "$repetitions" <<'PY'
import json
import sys

results_path, doc_path, update_docs, repetitions = sys.argv[1], sys.argv[2], sys.argv[3] == "1", sys.argv[4]
with open(results_path) as f:
    results = json.load(f)

SCALE = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
medians = {}
for b in results["benchmarks"]:
    if b.get("aggregate_name") != "median":
        continue
    # Drop the suffixes Google Benchmark adds for options: /process_time, /real_time,
    # /iterations:N, /min_time:X, /repeats:N.
    name = "/".join(part for part in b["run_name"].split("/")
                    if part not in ("process_time", "real_time")
                    and not part.startswith(("iterations:", "min_time:", "repeats:")))
    # Process-wide CPU time and wall time: the Monte Carlo rows use wall time (both cores).
    seconds = b["real_time"] * SCALE[b["time_unit"]]
    medians[name] = {"seconds": seconds, "cpu": b["cpu_time"] * SCALE[b["time_unit"]],
                     "counters": b}


def seconds(name):
    return medians[name]["seconds"] if name in medians else None


def counter(name, key):
    return medians[name]["counters"].get(key) if name in medians else None


def fmt_time(s):
    if s is None:
        return "n/a"
    if s < 1e-6:
        return f"{s * 1e9:.0f} ns"
    if s < 1e-3:
        return f"{s * 1e6:.1f} us"
    if s < 1.0:
        return f"{s * 1e3:.2f} ms"
    return f"{s:.2f} s"


def verdict(ok):
    return "met" if ok else "**missed**"


rows = []
paper = "irb140-paper"


def single(label, name, target="", check=None):
    s = seconds(name)
    met = "" if check is None or s is None else verdict(check(s))
    rows.append((label, fmt_time(s), "", "", "", "", target, met))


def paired(label, stem, target="", check=None, ratio_target=None):
    own, ceres = seconds(stem + "/kincal"), seconds(stem + "/ceres")
    shared = seconds(stem + "/ceres-shared")
    ratio = ceres / own if own and ceres else None
    shared_ratio = shared / own if own and shared else None
    checks = []
    if check is not None and own is not None:
        checks.append(check(own))
    if ratio_target is not None and ratio is not None:
        checks.append(ratio >= ratio_target)
    met = verdict(all(checks)) if checks else ""
    rows.append((label, fmt_time(own), fmt_time(ceres), f"{ratio:.1f}x" if ratio else "n/a",
                 fmt_time(shared), f"{shared_ratio:.1f}x" if shared_ratio else "n/a", target,
                 met))


single("forward kinematics, one pose", f"forward_kinematics/{paper}")
single("identification Jacobian, one pose (3 x 30)", f"pose_jacobian/{paper}")
single("identification Jacobian, 30 poses (90 x 30)", f"identification_jacobian/{paper}/30")
single("identifiability analysis, 90 x 30 (30 -> 24 parameters)", f"identifiability/{paper}/30")
paired("**paper's calibration: Jacobian + analysis + solver, 30 poses**",
       f"calibration/{paper}/30", "<= 100 us, >= 10x Ceres", lambda s: s <= 100e-6, 10.0)
paired("solver alone, paper's problem (24 parameters, 30 poses)", f"solve/{paper}/30",
       ">= 10x Ceres", None, 10.0)
paired("7-axis iiwa14: Jacobian + analysis + solver, 30 poses", "calibration/iiwa14/30")
paired("7-axis iiwa14: solver alone, 30 poses", "solve/iiwa14/30")
paired("solver alone, 1,000 poses", f"solve/{paper}/1000")
paired("solver alone, 10,000 poses", f"solve/{paper}/10000", "<= 50 ms",
       lambda s: s <= 50e-3)

def monte_carlo(threads, bold):
    name = f"monte_carlo/{paper}/1000/threads:{threads}"
    wall = seconds(name)
    rate = 1000 / wall if wall else None
    # Process CPU time over wall time: how many cores the study actually had.
    cores = medians[name]["cpu"] / wall if wall else None
    label = f"Monte Carlo, 1,000 simulated calibrations, {threads} thread{'s' if threads > 1 else ''}"
    if bold:
        label = "**" + label + "**"
    text = f"{rate:.0f} calibrations/s on {cores:.2f} cores" if rate else "n/a"
    target = ""
    met = ""
    if threads == 2:
        target = ">= 5,000/s: " + text
        met = verdict(rate >= 5000) if rate else ""
    else:
        target = text
    rows.append((label, fmt_time(wall), "", "", "", "", target, met))


monte_carlo(1, False)
monte_carlo(2, True)
alloc = counter(f"lm_allocations/{paper}", "allocations_per_iteration")
rows.append(("heap allocations per solver iteration", "" if alloc is None else f"{alloc:g}", "",
             "", "", "", "0", "" if alloc is None else verdict(alloc == 0)))

lines = ["| benchmark | kincal | Ceres | Ceres / kincal | Ceres, shared kernel | ratio | target "
         "| |",
         "|---|---:|---:|---:|---:|---:|---|---|"]
lines += ["| " + " | ".join(r) + " |" for r in rows]

# Linearity: time per pose and per solver iteration against the number of poses.
lin = ["", "| poses | solver time | iterations | per pose and iteration |", "|---:|---:|---:|---:|"]
per = {}
for poses in (30, 100, 300, 1000, 3000, 10000):
    name = f"solve/{paper}/{poses}/kincal"
    s, it = seconds(name), counter(name, "solver_iterations")
    if s is None or not it:
        continue
    per[poses] = s / poses / it
    lin.append(f"| {poses:,} | {fmt_time(s)} | {it:g} | {per[poses] * 1e9:.0f} ns |")
if 1000 in per and 10000 in per:
    lin.append("")
    lin.append(f"Per pose and iteration, 10,000 poses cost {per[10000] / per[1000]:.2f} times what "
               "1,000 poses do (1.00 is exactly linear).")

# Singular values alone (the identifiability analysis): kincal's LAPACK call against the others.
svd_methods = ["kincal-lapack-gesvd", "lapack-gesdd", "eigen-bdcsvd", "eigen-jacobisvd"]
svd = ["", "| singular values of | kincal (LAPACK dgesvd) | LAPACK dgesdd | Eigen BDCSVD | "
       "Eigen JacobiSVD |", "|---|---:|---:|---:|---:|"]
for label, stem in (("90 x 30 (paper)", f"{paper}/30"), ("300 x 37 (iiwa14)", "iiwa14/100"),
                    ("30000 x 30", f"{paper}/10000")):
    cells = [fmt_time(seconds(f"singular_values/{stem}/{m}")) for m in svd_methods]
    svd.append(f"| {label} | " + " | ".join(cells) + " |")
lin += svd

ctx = results.get("context", {})
load = ctx.get("load_avg", [])
header = [f"Medians of {repetitions} repetitions; {ctx.get('num_cpus', '?')} CPUs at "
          f"{ctx.get('mhz_per_cpu', '?')} MHz, load average "
          f"{', '.join(f'{x:.2f}' for x in load) if load else 'n/a'} at the start; "
          f"{ctx.get('date', '')}.", ""]
table = "\n".join(header + lines + lin) + "\n"
print(table)

if update_docs:
    begin, end = "<!-- benchmark-table:begin -->", "<!-- benchmark-table:end -->"
    with open(doc_path) as f:
        doc = f.read()
    if begin in doc and end in doc:
        head, rest = doc.split(begin, 1)
        _, tail = rest.split(end, 1)
        with open(doc_path, "w") as f:
            f.write(head + begin + "\n" + table + end + tail)
        print(f"updated {doc_path}")
    else:
        print(f"{doc_path} has no benchmark-table markers: not updated", file=sys.stderr)
PY
