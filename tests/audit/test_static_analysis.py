#!/usr/bin/env python3
"""The static-analysis gate can fail: with one disposition removed the kernel
finding it covered fails the run, and a disposition that matches nothing is
refused as stale; with the committed dispositions the run passes.
Usage: test_static_analysis.py TOOL BUILD
Verifies: REQ-EVD-004, REQ-KER-046 (the clang-tidy half: checks from the root .clang-tidy)"""
import json
import os
import subprocess
import sys
import tempfile

tool, build = sys.argv[1], sys.argv[2]
root = os.path.dirname(os.path.dirname(os.path.abspath(tool)))
committed = json.load(open(os.path.join(root, "kernel/static_analysis.json")))
failures = []


def run(disp):
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(disp, f)
    r = subprocess.run([sys.executable, tool, "--build", build, "--dispositions", f.name], capture_output=True, text=True)
    os.remove(f.name)
    return r


r = run(committed)
if r.returncode != 0:
    failures.append(f"committed dispositions: exit {r.returncode}\n{r.stdout}{r.stderr}")
dropped = dict(committed, dispositions=committed["dispositions"][1:])
r = run(dropped)
if r.returncode != 1 or "UNDISPOSITIONED" not in r.stdout:
    failures.append(f"a finding without disposition was not refused: exit {r.returncode}\n{r.stdout}")
stale = dict(committed, dispositions=committed["dispositions"] + [
    {"tool": "cppcheck", "id": "nullPointer", "file": "kernel/src/config.cpp", "match": "cfg", "reason": "planted"}])
r = run(stale)
if r.returncode != 1 or "stale disposition" not in r.stdout:
    failures.append(f"a stale disposition was not refused: exit {r.returncode}\n{r.stdout}")
for f in failures:
    print("FAIL:", f)
print(f"{3 - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
