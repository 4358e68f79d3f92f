#!/usr/bin/env python3
"""Verifies: REQ-TRC-001
The trace checker passes on a consistent tree and fails, naming the cause, on
an unknown ID, an unverified requirement and an unimplemented one.
Usage: test_trace_check.py PATH/TO/trace_check.py"""
import os
import subprocess
import sys
import tempfile

CHECKER = sys.argv[1]


def tree(files):
    d = tempfile.mkdtemp(prefix="trace_test_")
    for rel, text in files.items():
        p = os.path.join(d, rel)
        os.makedirs(os.path.dirname(p), exist_ok=True)
        with open(p, "w") as f:
            f.write(text)
    return d


def check(files):
    d = tree(files)
    r = subprocess.run([sys.executable, CHECKER, "--root", d, "--out", os.path.join(d, "m.md")],
                       capture_output=True, text=True)
    return r.returncode, r.stdout


# Citations and IDs are assembled here so that the real tree's scan does not
# take these fixtures for citations.
IMPL, VER = "Imple" + "ments:", "Veri" + "fies:"
R1, R2, R9, I1 = "REQ-" + "KER-001", "REQ-" + "KER-002", "REQ-" + "KER-999", "INV-" + "01"
SPEC = f"| {R1} | a | T |\n| {R2} | b | T |\n"
INV = f"| {I1} | c | property |\n"
GOOD = {
    "spec/requirements.md": SPEC,
    "spec/invariants.md": INV,
    "kernel/a.cpp": f"// {IMPL} {R1},\n// {R2}\n",
    "tests/t.cpp": f"// {VER} {R1}, {R2}, {I1}\n",
}
failures = 0


def expect(name, files, rc, text):
    global failures
    got_rc, out = check(files)
    ok = got_rc == rc and text in out
    print(("ok   " if ok else "FAIL ") + name)
    if not ok:
        print(out)
        failures += 1


expect("consistent tree passes", GOOD, 0, "0 problems")
bad = dict(GOOD, **{"tests/u.cpp": f"// {VER} {R9}\n"})
expect("unknown ID fails", bad, 1, f"unknown ID {R9}")
bad = dict(GOOD, **{"tests/t.cpp": f"// {VER} {R1}, {I1}\n"})
expect("unverified requirement fails", bad, 1, f"{R2}: nothing verifies it")
bad = dict(GOOD, **{"kernel/a.cpp": f"// {IMPL} {R1}\n"})
expect("unimplemented requirement fails", bad, 1, f"{R2}: nothing implements it")
bad = dict(GOOD, **{"tests/t.cpp": f"// {VER} {R1}, {R2}\n"})
expect("unchecked invariant fails", bad, 1, f"{I1}: nothing verifies it")
bad = dict(GOOD, **{"kernel/b.cpp": f"// {VER} {R1}\n", "tests/t.cpp": f"// {VER} {R2}, {I1}\n"})
expect("a verification claimed by code does not count", bad, 1, f"{R1}: nothing verifies it")
print(f"trace checker: {6 - failures} passed, {failures} failed")
sys.exit(1 if failures else 0)
