#!/usr/bin/env python3
"""Verifies: REQ-KER-040
Every kernel translation unit in compile_commands.json is compiled as C++17
with the kernel's required code-generation and warning flags, and with none
of the flags that would void the floating-point argument.
Usage: check_flags.py BUILD_DIR"""
import json
import os
import shlex
import sys

REQUIRED = ["-std=c++17", "-fno-exceptions", "-fno-rtti", "-ffp-contract=off", "-fno-math-errno",
            "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-Wconversion", "-Wshadow",
            "-Wdouble-promotion", "-Wold-style-cast"]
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
    for b in bad:
        print(b)
    print(f"check_flags: {len(units)} kernel units, {len(bad)} problems")
    return 1 if bad or not units else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
