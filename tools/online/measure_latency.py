#!/usr/bin/env python3
"""Measures the online pipeline's end-to-end latency (issue #20, spec/channel.md
"Latency budget") and records it for the evidence bundle.

  measure_latency.py [--ssm SSM] [--cell CELL] [--script NAME] [--loops N]
                     [--budget-from CELL] [--out FILE]

Runs scripts/run_online.sh: `ssm monitor --listen`, `ssm robot` and
`ssm perceive --source sim` as three processes on UDP 127.0.0.1, SCRIPT played
LOOPS times at 30 fps (601 frames per loop of the wrist script: 17 loops give
10,217 frames, about 6 minutes). Run it on a quiet machine: the simulated
camera's rendering is most of the latency and slows with the load.

From the run's own files it records:
- capture to decision applied by `ssm robot` (p50 / p99 / max, the robot's
  --stats), the end-to-end figure;
- capture to the monitor's step on the frame (from each decision line);
- frames sent and how many took longer than the frame period, the monitor's
  steps on frames and its steps at the deadline (no frame within --timeout:
  before the first frame), the channel faults each receiver counted.

Checks, each named in the record:
- at least 10,000 samples (fewer: the verdict is INCOMPLETE);
- the monitor stepped on every frame sent (one decision line per frame,
  besides its steps at the deadline);
- the largest capture-to-applied latency is within the sensing latency that
  the cell of --budget-from carries in its T_r (separation.iso15066.
  sensing_latency; default examples/paper/scenario_a_iso15066.json): a longer
  one means the example's S_p assumes a faster chain than this one (FAIL).

Without --ssm the tool first builds build/release's ssm from this tree (as
scripts/run_paper.sh does) and measures that binary; the sources must not
change while it runs. The record (default tools/online/latency.json, written
atomically) holds the source state, the SHA-256 of the pipeline's sources
(kernel/, adapters/, apps/, scripts/run_online.sh), the measured binary's
SHA-256 and whether the tool built it; the evidence bundle shows it STALE when
those sources are not this tree's, or when the tool did not build the binary
(--ssm: it cannot vouch for what that binary was built from). Exit status:
0 PASS, 1 FAIL or INCOMPLETE, 2 the run did not happen (a message names why).
Implements: REQ-EVD-006"""
import argparse
import hashlib
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import source_state  # noqa: E402

# The sources whose change makes a recorded latency stale.
SOURCES = ["kernel", "adapters", "apps", "scripts/run_online.sh"]
MIN_SAMPLES = 10000


def die(msg):
    """The run did not happen: the message on standard error, exit status 2 (as documented)."""
    print(msg, file=sys.stderr)
    sys.exit(2)


def no_duplicates(pairs):
    """json object_pairs_hook: a key given twice is refused, not silently the last one."""
    keys = [k for k, _ in pairs]
    dup = next((k for k in keys if keys.count(k) > 1), None)
    if dup is not None:
        raise ValueError(f"duplicate key {dup!r}")
    return dict(pairs)


def load_json(path):
    return json.load(open(path), object_pairs_hook=no_duplicates)


def sources_sha256(root):
    """SHA-256 over the tracked files under SOURCES (name and content, in git's order)."""
    files = subprocess.run(["git", "-C", root, "ls-files", "--"] + SOURCES, capture_output=True, text=True,
                           check=True).stdout.split()
    h = hashlib.sha256()
    for f in files:
        h.update(f.encode() + b"\0" + open(os.path.join(root, f), "rb").read() + b"\0")
    return h.hexdigest()


def percentiles(xs):
    """p50 / p99 / max (nearest rank) in ms of samples in ms."""
    s = sorted(xs)
    rank = lambda q: s[max(0, math.ceil(q * len(s)) - 1)]
    return {"p50_ms": round(rank(0.50), 3), "p99_ms": round(rank(0.99), 3), "max_ms": round(s[-1], 3),
            "samples": len(s)}


def budget_ms(cell):
    try:
        v = load_json(cell)["separation"]["iso15066"]["sensing_latency"]
    except (OSError, ValueError, KeyError, TypeError) as ex:
        die(f"measure_latency: --budget-from {cell}: no separation.iso15066.sensing_latency ({ex})")
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not 0 < v < 10:
        die(f"measure_latency: --budget-from {cell}: separation.iso15066.sensing_latency is {v!r}, "
                 "not a time in seconds")
    return 1e3 * v


def build_release():
    """build/release's ssm from this tree now, configured as scripts/run_paper.sh configures it."""
    out = os.path.join(ROOT, "build/release")
    print("measure_latency: building ssm in build/release from this tree", flush=True)
    for cmd in (["cmake", "-S", ROOT, "-B", out, "-DCMAKE_BUILD_TYPE=Release", "-DSSM_BUILD_TESTS=OFF",
                 "-DSSM_BUILD_BENCH=OFF"],
                ["cmake", "--build", out, f"-j{os.cpu_count() or 1}", "--target", "ssm"]):
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            die(f"measure_latency: {' '.join(cmd)} failed: {(r.stdout + r.stderr).strip()[-600:]}")
    return os.path.join(out, "apps/ssm/ssm")


def ssm_to_measure(given):
    """The binary to measure and whether the tool built it (from this tree, without --ssm)."""
    if given is None:
        return build_release(), True
    if not os.access(given, os.X_OK):
        die(f"measure_latency: --ssm {given} is not an executable")
    print(f"measure_latency: --ssm {given}: not built by the tool, so the record cannot vouch for its sources",
          flush=True)
    return given, False


def file_sha256(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def run_pipeline(a, work):
    """scripts/run_online.sh into work, with progress every 20 s from the monitor's decision lines."""
    cmd = [os.path.join(ROOT, "scripts/run_online.sh"), a.ssm, a.cell, a.script, str(a.loops), work]
    start = time.time()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    while p.poll() is None:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            try:
                n = sum(1 for _ in open(os.path.join(work, "monitor.jsonl")))
            except OSError:
                n = 0
            print(f"measure_latency: {n} frames stepped ({time.time() - start:.0f} s)", flush=True)
    err = p.stderr.read()
    if p.returncode != 0:
        die(f"measure_latency: scripts/run_online.sh failed ({p.returncode}): {err.strip()[-400:]}; see {work}")
    return time.time() - start


def read_run(work):
    def load(name):
        try:
            return load_json(os.path.join(work, name))
        except (OSError, ValueError) as ex:
            die(f"measure_latency: the run wrote no readable {name} ({ex}); see {work}")
    robot, perceive = load("robot_stats.json"), load("perceive.json")
    # A step on a frame: a new capture time accepted, or a frame refused (a human fault other than
    # TIMEOUT alone). The others are the monitor's steps at its deadline (before the first frame).
    steps, faults, deadline, seen = [], {"human": 0, "robot": 0}, 0, set()
    for n, line in enumerate(open(os.path.join(work, "monitor.jsonl")), 1):
        try:
            d = json.loads(line, object_pairs_hook=no_duplicates)
            human = d["channel"]["human"]
            if human == ["TIMEOUT"] or (not human and d["capture_ns"] in seen):
                deadline += 1
                continue
            seen.add(d["capture_ns"])
            steps.append((d["now_ns"] - d["capture_ns"]) * 1e-6)
            for k in faults:
                faults[k] += len(d["channel"][k])
        except (ValueError, KeyError, TypeError) as ex:
            die(f"measure_latency: monitor.jsonl line {n} is not a decision line ({ex})")
    return robot, perceive, steps, faults, deadline


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ssm", help="the ssm binary to measure (default: build/release's, built first from this "
                    "tree; a binary given here makes the record STALE in the evidence bundle)")
    ap.add_argument("--cell", default=os.path.join(ROOT, "examples/paper/scenario_a.json"))
    ap.add_argument("--script", default="wrist")
    ap.add_argument("--loops", type=int, default=17, help="times the script is played (default 17)")
    ap.add_argument("--budget-from", default=os.path.join(ROOT, "examples/paper/scenario_a_iso15066.json"))
    ap.add_argument("--out", default=os.path.join(ROOT, "tools/online/latency.json"))
    a = ap.parse_args()
    if a.loops < 1:
        die(f"measure_latency: --loops {a.loops}: at least 1")
    budget = budget_ms(a.budget_from)
    state, digest = source_state.state(), sources_sha256(ROOT)
    a.ssm, built = ssm_to_measure(a.ssm)
    binary = file_sha256(a.ssm)
    version = subprocess.run([a.ssm, "--version"], capture_output=True, text=True).stdout.strip().splitlines()
    work = tempfile.mkdtemp(prefix="ssm_latency_")  # kept when the run fails, for its logs
    print(f"measure_latency: {a.script} x {a.loops} at 30 fps through three processes ({a.ssm})", flush=True)
    wall = run_pipeline(a, work)
    robot, perceive, steps, faults, deadline = read_run(work)
    if sources_sha256(ROOT) != digest or file_sha256(a.ssm) != binary:
        die(f"measure_latency: the pipeline's sources or the binary changed during the run: no record; see {work}")
    applied = {k: round(v, 3) if isinstance(v, float) else v for k, v in robot["latency"].items()}
    if not steps or not applied.get("samples"):
        die(f"measure_latency: {len(steps)} monitor steps, {applied.get('samples')} decisions applied by the "
                 f"robot: no latency to measure; see {work}")
    shutil.rmtree(work)
    checks = [
        {"check": f"at least {MIN_SAMPLES} samples", "value": applied["samples"],
         "verdict": "PASS" if applied["samples"] >= MIN_SAMPLES else "INCOMPLETE"},
        {"check": "the monitor stepped on every frame sent",
         "value": f"{len(steps)} steps on frames, {perceive['frames']} frames ({deadline} steps at the deadline besides)",
         "verdict": "PASS" if len(steps) == perceive["frames"] else "FAIL"},
        {"check": f"largest capture-to-applied latency within the {budget:g} ms sensing latency of "
                  f"{os.path.relpath(a.budget_from, ROOT)}", "value": applied["max_ms"],
         "verdict": "PASS" if applied["max_ms"] <= budget else "FAIL"},
    ]
    vs = [c["verdict"] for c in checks]
    verdict = "FAIL" if "FAIL" in vs else ("INCOMPLETE" if "INCOMPLETE" in vs else "PASS")
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "unknown")
    record = {"tool": "tools/online/measure_latency.py", "source": state, "files": SOURCES, "files_sha256": digest,
              "ssm_version": version[0] if version else "unknown", "ssm_sha256": binary, "ssm_built_by_tool": built,
              "host": {"cpu": cpu, "cores": os.cpu_count()},
              "cell": os.path.relpath(a.cell, ROOT), "script": a.script, "loops": a.loops,
              "capture_to_applied": applied, "capture_to_step": percentiles(steps),
              "frames_sent": perceive["frames"], "frames_late": perceive["late"],
              "monitor_channel_faults": faults, "monitor_deadline_steps": deadline, "robot_decisions": robot["decisions"],
              "budget_ms": budget, "checks": checks, "verdict": verdict, "wall_s": round(wall)}
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out + ".tmp", "w") as f:
        json.dump(record, f, indent=1, sort_keys=True)
        f.write("\n")
    os.replace(a.out + ".tmp", a.out)
    for c in checks:
        print(f"measure_latency: {c['verdict']}: {c['check']} ({c['value']})")
    print(f"measure_latency: {verdict}: capture to applied p50 {applied['p50_ms']} / p99 {applied['p99_ms']} / "
          f"max {applied['max_ms']} ms over {applied['samples']} samples; {a.out}")
    return 0 if verdict == "PASS" else 1


if __name__ == "__main__":
    sys.exit(main())
