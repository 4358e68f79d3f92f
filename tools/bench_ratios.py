#!/usr/bin/env python3
"""Runs bench_step and prints every kernel case as a ratio to the references
measured in the same run (issue #18): the bare mode loop for x86-64-v3 and for
the baseline ISA (bench/bare_loop.hpp), and the scalar loop with a square root
per pair. Medians over --repetitions runs; the spread (min..max) beside.

  bench_ratios.py BENCH_STEP [--v3 BENCH_STEP_V3] [--repetitions N] [--json OUT]

BENCH_STEP_V3 is bench_step of a build configured with
-DSSM_KERNEL_ARCH=x86-64-v3 (REQ-KER-074); the x86-64-v3 targets are then
judged on that kernel, the baseline one (2x the scalar loop) on BENCH_STEP.
Each binary's kernel is compared with the references it measured itself.

The targets of issue #18 are printed with "met" or "NOT met" as measured; this
tool never fails on them (a benchmark is evidence, not a gate)."""
import argparse
import json
import statistics
import subprocess
import sys
from collections import defaultdict

CASES = ["1/18/3", "1/25/16", "8/25/32", "8/32/64"]
# Issue #18's worst case (bench_step.cpp WorstCase): the capacities (16384
# pairs) with every other keypoint missing, hysteresis and hold active, the
# robot through the kernel's FK; reported as ratios to the 8/32/64 references.
WORST = {"worst": "BM_WorstCaseStep", "worst_iso": "BM_WorstCaseStepIso"}
NAMES = {"kernel": "BM_KernelStep", "iso": "BM_KernelStepIso", "directed": "BM_KernelStepIsoDirected",
         "scalar": "BM_ScalarSqrtBaseline",
         "bare_v3": "BM_BareLoopV3", "bare_base": "BM_BareLoopBase"}


def worst_table(med, spread):
    """The worst-case rows, as ratios to the all-present 8/32/64 references."""
    ref = {k: med[(n, "8/32/64")] for k, n in NAMES.items()}
    worst_rows = []
    print()
    print(f"{'worst case (16384 pairs)':<28}{'ns':>12}{'x bare v3':>11}{'x bare base':>13}{'x scalar':>10}"
          f"{'x kernel 8/32/64 present':>26}")
    for k, n in WORST.items():
        w = med[(n, "")]
        row = dict(case=k, ns=w, spread_ns=spread[(n, "")], over_bare_v3=w / ref["bare_v3"],
                   over_bare_base=w / ref["bare_base"], over_scalar=w / ref["scalar"],
                   over_kernel_present=w / ref["kernel" if k == "worst" else "iso"])
        worst_rows.append(row)
        print(f"{n:<28}{w:>12.0f}{row['over_bare_v3']:>10.1f}x{row['over_bare_base']:>12.1f}x"
              f"{row['over_scalar']:>9.2f}x{row['over_kernel_present']:>25.2f}x")
    return worst_rows


def measure(bench, repetitions):
    """Medians and spreads (ns) of every reference and kernel case of one
    bench_step binary, its benchmarks randomly interleaved (so that slow and
    fast phases of this VM spread over all of them), or None on an error."""
    filt = "|".join(NAMES.values())
    worst = "|".join(WORST.values())
    r = subprocess.run([bench, f"--benchmark_filter=^(({filt})/|({worst})$)", f"--benchmark_repetitions={repetitions}",
                        "--benchmark_enable_random_interleaving=true", "--benchmark_format=json"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stderr[-2000:], file=sys.stderr)
        return None
    data = json.loads(r.stdout)
    times = defaultdict(list)
    for b in data["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        if b.get("error_occurred"):
            print(f"bench_ratios: {b['name']}: {b.get('error_message')}", file=sys.stderr)
            return None
        name, case = b["run_name"].split("/", 1) if "/" in b["run_name"] else (b["run_name"], "")
        times[(name, case)].append(b["real_time"] if b["time_unit"] == "ns" else b["real_time"] * 1000)
    med = {k: statistics.median(v) for k, v in times.items()}
    spread = {k: (min(v), max(v)) for k, v in times.items()}
    return med, spread, data.get("context", {})


def case_rows(med, spread, label):
    """One row per case: the kernel against the references of the same run."""
    rows = []
    print(f"{label}")
    print(f"{'case (persons/types/robots)':<28}{'kernel ns':>12}{'bare v3':>10}{'kernel/v3':>11}{'kernel-v3':>11}"
          f"{'bare base':>11}{'scalar':>10}{'scalar/kernel':>15}{'iso/kernel':>12}{'directed/iso':>14}")
    for case in CASES:
        g = {k: med[(n, case)] for k, n in NAMES.items()}
        row = dict(case=case, **{k + "_ns": v for k, v in g.items()},
                   kernel_spread_ns=spread[(NAMES["kernel"], case)],
                   kernel_over_bare_v3=g["kernel"] / g["bare_v3"], kernel_minus_bare_v3_ns=g["kernel"] - g["bare_v3"],
                   kernel_over_bare_base=g["kernel"] / g["bare_base"],
                   scalar_over_kernel=g["scalar"] / g["kernel"], iso_over_kernel=g["iso"] / g["kernel"],
                   directed_over_iso=g["directed"] / g["iso"])
        rows.append(row)
        print(f"{case:<28}{g['kernel']:>12.1f}{g['bare_v3']:>10.1f}{row['kernel_over_bare_v3']:>10.2f}x"
              f"{row['kernel_minus_bare_v3_ns']:>10.1f} {g['bare_base']:>10.1f}{g['scalar']:>10.1f}"
              f"{row['scalar_over_kernel']:>14.2f}x{row['iso_over_kernel']:>11.2f}x{row['directed_over_iso']:>13.2f}x")
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bench", help="bench_step of the default (baseline ISA) build")
    ap.add_argument("--v3", default=None, help="bench_step of a build with -DSSM_KERNEL_ARCH=x86-64-v3")
    ap.add_argument("--repetitions", type=int, default=3)
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    base = measure(a.bench, a.repetitions)
    v3 = measure(a.v3, a.repetitions) if a.v3 else None
    if base is None or (a.v3 and v3 is None):
        return 2
    rows = case_rows(base[0], base[1], "kernel built for the baseline ISA (x86-64, 2 lanes)")
    by = {r["case"]: r for r in rows}
    worst_rows = worst_table(base[0], base[1])
    rows_v3, fast = [], by
    if v3:
        print()
        rows_v3 = case_rows(v3[0], v3[1], "kernel built with SSM_KERNEL_ARCH=x86-64-v3 (4 lanes)")
        fast = {r["case"]: r for r in rows_v3}
        worst_v3 = worst_table(v3[0], v3[1])
    isa = "x86-64-v3 kernel" if v3 else "baseline kernel (no --v3 build given)"
    targets = [
        (f"6400 pairs: {isa} <= 1.2x the bare x86-64-v3 loop", fast["8/25/32"]["kernel_over_bare_v3"] <= 1.2,
         f"{fast['8/25/32']['kernel_over_bare_v3']:.2f}x"),
        (f"paper cell: {isa} <= bare x86-64-v3 loop + 25 ns", fast["1/18/3"]["kernel_minus_bare_v3_ns"] <= 25.0,
         f"+{fast['1/18/3']['kernel_minus_bare_v3_ns']:.1f} ns"),
    ] + [(f"{c}: baseline kernel >= 2x faster than the scalar sqrt loop", by[c]["scalar_over_kernel"] >= 2.0,
          f"{by[c]['scalar_over_kernel']:.2f}x") for c in CASES]
    print()
    for what, ok, val in targets:
        print(f"  {'met    ' if ok else 'NOT met'}  {what}: {val}")
    if a.json:
        out = {"rows": rows, "worst_case": worst_rows, "targets": [dict(target=t, met=ok, value=v) for t, ok, v in targets],
               "context": base[2]}
        if v3:
            out.update(rows_v3=rows_v3, worst_case_v3=worst_v3)
        with open(a.json + ".tmp", "w") as f:
            json.dump(out, f, indent=1)
        import os
        os.replace(a.json + ".tmp", a.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
