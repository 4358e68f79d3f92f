#!/usr/bin/env python3
"""Verifies: REQ-KER-046
The kernel's sources (kernel/src) are formatted as the root .clang-format says
(clang-format-14 --dry-run -Werror). The public header kernel/include/ssm/ssm.h
is laid out by hand (aligned comment columns of a C header) and not checked.
Before the check, a planted misformatted copy must be refused (the check can
fail). Usage: check_format.py SOURCE_DIR"""
import glob
import os
import shutil
import subprocess
import sys
import tempfile

TOOL = "clang-format-14"


def unformatted(root, files):
    r = subprocess.run([TOOL, "--dry-run", "-Werror", f"--style=file:{os.path.join(root, '.clang-format')}"] + files,
                       capture_output=True, text=True)
    return sorted({line.split(":")[0] for line in r.stderr.splitlines() if ": error:" in line}), r.returncode


def main(root):
    if shutil.which(TOOL) is None:
        print(f"check_format: {TOOL} is not installed (scripts/setup.sh core installs it)")
        return 1
    files = sorted(glob.glob(os.path.join(root, "kernel/src/*.cpp")) + glob.glob(os.path.join(root, "kernel/src/*.hpp")))
    with tempfile.TemporaryDirectory() as tmp:
        planted = os.path.join(tmp, "planted.cpp")
        with open(files[0]) as f, open(planted, "w") as g:
            g.write(f.read() + "\nint   planted_misformat (int a){return a ;}\n")
        bad, rc = unformatted(root, [planted])
        if rc == 0 or not bad:
            print("check_format: a planted misformatted file was not refused")
            return 1
    bad, rc = unformatted(root, files)
    for b in bad:
        print(f"{os.path.relpath(b, root)}: not formatted (run {TOOL} -i on it)")
    print(f"check_format: {len(files)} kernel files, {len(bad)} not formatted (a planted one refused)")
    return 1 if rc != 0 or not files else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
