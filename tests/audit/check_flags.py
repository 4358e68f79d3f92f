#!/usr/bin/env python3
"""Verifies: REQ-KER-040, REQ-KER-074
Every kernel translation unit in compile_commands.json is compiled as C++17
with the kernel's required code-generation and warning flags, and with none
of the flags that would void the floating-point argument; an ISA option, if
any, is -march=x86-64-v3 (SSM_KERNEL_ARCH). The kernel's compiled objects
contain no fused multiply-add instruction (objdump): the proofs model
separate roundings, and an ISA with FMA must not contract.
Usage: check_flags.py BUILD_DIR"""
import glob
import json
import os
import re
import shlex
import subprocess
import sys

REQUIRED = ["-std=c++17", "-fno-exceptions", "-fno-rtti", "-ffp-contract=off", "-fno-math-errno",
            "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-Wconversion", "-Wshadow",
            "-Wdouble-promotion", "-Wold-style-cast"]
ALLOWED_MARCH = ["-march=x86-64-v3"]
FMA = re.compile(r"\bv?fn?m(add|sub)(add|sub)?[0-9]*[ps][sd]\b")
FORBIDDEN = ["-ffast-math", "-Ofast", "-ffinite-math-only", "-funsafe-math-optimizations",
             "-fassociative-math", "-freciprocal-math", "-ffp-contract=fast"]


def main(build):
    db = json.load(open(os.path.join(build, "compile_commands.json")))
    units = [e for e in db if "/kernel/src/" in e["file"]]
    bad = []
    for e in units:
        args = e.get("arguments") or shlex.split(e["command"])
        for f in REQUIRED:
            if f not in args:
                bad.append(f"{e['file']}: missing {f}")
        for f in FORBIDDEN:
            if f in args:
                bad.append(f"{e['file']}: forbidden {f}")
        for f in args:
            if (f.startswith("-march=") or f.startswith("-mfma")) and f not in ALLOWED_MARCH:
                bad.append(f"{e['file']}: ISA option {f} is not one the kernel is tested for")
    objs = sorted(glob.glob(os.path.join(build, "kernel", "CMakeFiles", "*.dir", "src", "*.o")))
    for o in objs:
        bad += fma_in(o)
    for b in bad:
        print(b)
    print(f"check_flags: {len(units)} kernel units, {len(objs)} kernel objects scanned for FMA, "
          f"{len(bad)} problems")
    return 1 if bad or not units or not objs else 0


def fma_in(obj):
    """The fused multiply-add instructions in one object file (none allowed)."""
    r = subprocess.run(["objdump", "-d", "--no-show-raw-insn", obj], capture_output=True, text=True)
    if r.returncode != 0:
        return [f"{obj}: objdump failed: {r.stderr.strip()[:200]}"]
    hits = [ln.strip() for ln in r.stdout.splitlines() if FMA.search(ln.split(":", 1)[-1])]
    return [f"{obj}: fused multiply-add: {h}" for h in hits[:5]]


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
