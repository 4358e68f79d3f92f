#!/usr/bin/env python3
"""Verifies: REQ-KER-042
Kernel sources include only freestanding standard headers and
the kernel's own headers. Usage: check_includes.py KERNEL_DIR"""
import os
import re
import sys

ALLOWED = {"cstddef", "cstdint", "climits", "cfloat", "limits", "type_traits",
           "stddef.h", "stdint.h", "float.h", "limits.h"}


def main(root):
    bad, n = [], 0
    for dirpath, _, files in os.walk(root):
        for f in files:
            if not f.endswith((".h", ".hpp", ".cpp", ".c")):
                continue
            path = os.path.join(dirpath, f)
            n += 1
            for lineno, line in enumerate(open(path), 1):
                m = re.match(r'\s*#\s*include\s*([<"])([^>"]+)[>"]', line)
                if not m:
                    continue
                kind, name = m.groups()
                if kind == '"' and (name.startswith("ssm/") or name.endswith(".hpp")) and "adapters" not in name:
                    continue
                if kind == "<" and name in ALLOWED:
                    continue
                bad.append(f"{path}:{lineno}: #include {kind}{name} not allowed in the kernel")
    for b in bad:
        print(b)
    print(f"check_includes: {n} files, {len(bad)} bad includes")
    return 1 if bad or n == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
