#!/usr/bin/env python3
"""Verifies: REQ-KER-042
Kernel sources include only freestanding standard headers and the kernel's
own headers: a quoted include must name a file of the kernel tree (beside the
including file or under KERNEL_DIR/include), so "ssm/config/..." or a path out
of the tree is refused. Before the check, planted bad includes in a copy of the
tree must each be refused (the check can fail). Usage: check_includes.py KERNEL_DIR"""
import os
import re
import shutil
import sys
import tempfile

ALLOWED = {"cstddef", "cstdint", "climits", "cfloat", "limits", "type_traits",
           "stddef.h", "stdint.h", "float.h", "limits.h"}
PLANTED = ['#include "ssm/config/cell_config.hpp"', '#include "../../adapters/json/include/ssm/json/strict.hpp"',
           '#include <vector>', '#include "missing.hpp"']


def kernel_file(root, dirpath, name):
    """The kernel file a quoted include names, or None."""
    top = os.path.realpath(root)
    for base in (dirpath, os.path.join(root, "include")):
        p = os.path.realpath(os.path.join(base, name))
        if os.path.isfile(p) and os.path.commonpath([p, top]) == top:
            return p
    return None


def check(root):
    bad, n = [], 0
    for dirpath, _, files in os.walk(root):
        for f in sorted(files):
            if not f.endswith((".h", ".hpp", ".cpp", ".c")):
                continue
            path = os.path.join(dirpath, f)
            n += 1
            for lineno, line in enumerate(open(path), 1):
                m = re.match(r'\s*#\s*include\s*([<"])([^>"]+)[>"]', line)
                if not m:
                    continue
                kind, name = m.groups()
                if kind == '"' and kernel_file(root, dirpath, name):
                    continue
                if kind == "<" and name in ALLOWED:
                    continue
                close = '"' if kind == '"' else ">"
                bad.append(f"{path}:{lineno}: #include {kind}{name}{close} not allowed in the kernel")
    return bad, n


def planted_refused(root):
    """Each planted include in a copy of the tree is refused."""
    ok = True
    for plant in PLANTED:
        with tempfile.TemporaryDirectory() as tmp:
            copy = os.path.join(tmp, "kernel")
            shutil.copytree(root, copy)
            target = os.path.join(copy, "src", "monitor.cpp")
            with open(target, "a") as f:
                f.write("\n" + plant + "\n")
            bad, _ = check(copy)
            if not any(b.endswith(f"{plant[len('#include '):]} not allowed in the kernel") for b in bad):
                print(f"check_includes: the planted {plant} was not refused")
                ok = False
    return ok


def main(root):
    if not planted_refused(root):
        return 1
    bad, n = check(root)
    for b in bad:
        print(b)
    print(f"check_includes: {n} files, {len(bad)} bad includes ({len(PLANTED)} planted ones refused)")
    return 1 if bad or n == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
