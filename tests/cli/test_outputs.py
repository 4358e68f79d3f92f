#!/usr/bin/env python3
"""The commands' outputs (REQ-OUT-001..003), through the ssm binary:
standard output to /dev/full fails; replay never replaces its session or a
folder holding it, not even with --force, and replaces a non-empty folder
only with --force; a lift whose write fails keeps the previous file and
leaves no temporary; simulate never overwrites a session without --force.
Usage: test_outputs.py SSM CELL
Verifies: REQ-OUT-001, REQ-OUT-002, REQ-OUT-003
"""
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile

ssm, cell = sys.argv[1:3]
failures = []
work = tempfile.mkdtemp(prefix="ssm_outputs_")


def run(args, **kw):
    return subprocess.run([ssm] + args, capture_output=True, text=True, **kw)


try:
    with open("/dev/full", "w") as full:
        r = subprocess.run([ssm, "matrix", cell], stdout=full, stderr=subprocess.PIPE, text=True)
    if r.returncode != 1 or "standard output: write failed" not in r.stderr:
        failures.append(f"matrix > /dev/full: exit {r.returncode}: {r.stderr.strip()[-200:]}")

    session = os.path.join(work, "session")
    r = run(["simulate", "--script", "wrist", "--fps", "1", "--width", "160", "--height", "120", "--no-color", "--out", session])
    if r.returncode != 0:
        raise SystemExit("simulate failed: " + r.stderr)
    before = sorted(os.listdir(session))
    r = run(["simulate", "--script", "wrist", "--fps", "1", "--out", session])
    if r.returncode == 0 or "exists and is not an empty folder (use --force" not in r.stderr:
        failures.append(f"simulate over a session without --force: exit {r.returncode}: {r.stderr.strip()[-200:]}")
    for target in (session, work):
        r = run(["replay", session, "--config", cell, "--out", target, "--force"])
        if r.returncode == 0 or "refused even with --force" not in r.stderr:
            failures.append(f"replay --out {target} --force: exit {r.returncode}: {r.stderr.strip()[-200:]}")
    if sorted(os.listdir(session)) != before:
        failures.append("the session changed")
    out = os.path.join(work, "replay")
    os.makedirs(out)
    open(os.path.join(out, "keep.txt"), "w").write("mine")
    r = run(["replay", session, "--config", cell, "--out", out])
    if r.returncode == 0 or not os.path.exists(os.path.join(out, "keep.txt")):
        failures.append(f"replay over a non-empty folder without --force: exit {r.returncode}")
    r = run(["replay", session, "--config", cell, "--out", out, "--force"])
    if r.returncode != 0 or os.path.exists(os.path.join(out, "keep.txt")) or \
            not os.path.exists(os.path.join(out, "decisions.jsonl")):
        failures.append(f"replay --force: exit {r.returncode}: {r.stderr.strip()[-200:]}")

    lifted = os.path.join(work, "frames.jsonl")
    open(lifted, "w").write("previous\n")

    def small_files():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (2000, resource.RLIM_INFINITY))

    r = subprocess.run([ssm, "lift", session, "--out", lifted], capture_output=True, text=True, preexec_fn=small_files)
    if r.returncode != 1 or "write failed" not in r.stderr:
        failures.append(f"lift with a failing write: exit {r.returncode}: {r.stderr.strip()[-200:]}")
    if open(lifted).read() != "previous\n":
        failures.append("lift with a failing write changed the previous file")
    left = [f for f in os.listdir(work) if f.startswith("frames.jsonl.tmp-")]
    if left:
        failures.append(f"temporaries left: {left}")
    r = run(["lift", session, "--out", lifted])
    if r.returncode != 0 or open(lifted).read() == "previous\n":
        failures.append(f"lift --out: exit {r.returncode}")
finally:
    shutil.rmtree(work, ignore_errors=True)
for f in failures:
    print("FAIL", f)
print("outputs: " + ("FAIL" if failures else "PASS"))
sys.exit(1 if failures else 0)
