#!/usr/bin/env python3
"""Verifies: REQ-KER-046, REQ-ARC-003
The kernel's sources (kernel/src) and the C++ of the adapters and the command
(adapters/, apps/) are formatted as their .clang-format says (clang-format-14
--dry-run -Werror, each file's nearest .clang-format: the root one for the
kernel, adapters/.clang-format and apps/.clang-format for the rest, which
inherit the root's and allow 120 columns). The public C headers
(kernel/include/ssm/ssm.h, adapters/cell/include/ssm/cell.h) are laid out by
hand (aligned comment columns) and not checked. Before the check, a planted
misformatted copy under each style must be refused (the check can fail).
Usage: check_format.py SOURCE_DIR"""
import glob
import os
import shutil
import subprocess
import sys
import tempfile

TOOL = "clang-format-14"
STYLES = [".clang-format", "adapters/.clang-format", "apps/.clang-format"]


def unformatted(files):
    r = subprocess.run([TOOL, "--dry-run", "-Werror", "--style=file"] + files, capture_output=True, text=True)
    return sorted({line.split(":")[0] for line in r.stderr.splitlines() if ": error:" in line}), r.returncode


def sources(root):
    out = glob.glob(os.path.join(root, "kernel/src/*.cpp")) + glob.glob(os.path.join(root, "kernel/src/*.hpp"))
    for top in ("adapters", "apps"):
        for ext in ("cpp", "hpp"):
            out += glob.glob(os.path.join(root, top, "**", "*." + ext), recursive=True)
    return sorted(out)


def planted_refused(root, files):
    """A misformatted line added to a formatted file is refused under each style."""
    with tempfile.TemporaryDirectory() as tmp:
        for style in STYLES:
            os.makedirs(os.path.join(tmp, os.path.dirname(style)), exist_ok=True)
            shutil.copy(os.path.join(root, style), os.path.join(tmp, style))
        for sub in ("kernel/src", "adapters/x/src", "apps/ssm"):
            prefix = os.path.join(root, sub.replace("/x/", "/json/")) + os.sep
            model = next(f for f in files if f.startswith(prefix))
            planted = os.path.join(tmp, sub, "planted.cpp")
            os.makedirs(os.path.dirname(planted), exist_ok=True)
            with open(model) as f, open(planted, "w") as g:
                g.write(f.read() + "\nint   planted_misformat (int a){return a ;}\n")
            bad, rc = unformatted([planted])
            if rc == 0 or not bad:
                print(f"check_format: a planted misformatted file under {sub} was not refused")
                return False
    return True


def main(root):
    if shutil.which(TOOL) is None:
        print(f"check_format: {TOOL} is not installed (scripts/setup.sh core installs it)")
        return 1
    for style in STYLES:
        if not os.path.isfile(os.path.join(root, style)):
            print(f"check_format: {style} is missing")
            return 1
    files = sources(root)
    if not files or not planted_refused(root, files):
        return 1
    bad, rc = unformatted(files)
    for b in bad:
        print(f"{os.path.relpath(b, root)}: not formatted (run {TOOL} -i on it)")
    kernel = sum(1 for f in files if os.path.relpath(f, root).startswith("kernel"))
    print(f"check_format: {kernel} kernel files and {len(files) - kernel} adapter and command files, "
          f"{len(bad)} not formatted (a planted one refused under each style)")
    return 1 if rc != 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
