#!/usr/bin/env python3
"""Verifies: REQ-ARC-001
Every adapter target and the command include only their own files and the
public headers of the targets they link, directly or through others, as the
CMake files declare them (ARCHITECTURE.md). "ssm/NAME/..." belongs to the target
in adapters/NAME, a flat "ssm/X.h" to the target whose include/ folder holds it ("ssm/ssm.h":
the kernel, "ssm/cell.h": adapters/cell); any other quoted include must name a
file of the including target's own folder. Before the check, planted includes in
a copy of the tree must be refused (the check can fail).
Usage: check_layers.py SOURCE_DIR"""
import os
import re
import shutil
import sys
import tempfile

SOURCES = (".h", ".hpp", ".cpp", ".c")
# (file to plant in, include, why it must be refused)
PLANTED = [("adapters/json/src/strict.cpp", '#include "ssm/config/cell_config.hpp"', "json does not link config"),
           ("adapters/robots/src/nao.cpp", '#include "cli.hpp"', "an adapter includes a file of the command"),
           ("adapters/output/src/atomic.cpp", '#include "ssm/ssm.h"', "output does not link the kernel"),
           ("kernel/src/fk.cpp", '#include "ssm/robots/robots.hpp"', "the kernel links no adapter"),
           ("adapters/config/src/sha256.cpp", '#include "ssm/cell.h"', "config does not link the cell loader")]


def cmake_text(path):
    return re.sub(r"#[^\n]*", "", open(path).read())


def targets(root):
    """{target: (folder, [linked names])} for the kernel, every adapter and apps/ssm."""
    found, alias = {}, {}
    dirs = ["kernel", "apps/ssm"] + [os.path.join("adapters", d) for d in sorted(os.listdir(os.path.join(root, "adapters")))]
    for d in dirs:
        p = os.path.join(root, d, "CMakeLists.txt")
        if not os.path.isfile(p):
            continue
        text = cmake_text(p)
        for m in re.finditer(r"add_library\(\s*(\S+)\s+(\S+)\s*(\S*)", text):
            name, kind, real = m.groups()
            if kind == "ALIAS":
                alias[name] = real.rstrip(")")
            elif name not in found:
                found[name] = (d, [])
        for m in re.finditer(r"target_link_libraries\(\s*(\S+)([^)]*)\)", text):
            if m.group(1) in found:
                found[m.group(1)][1].extend(w for w in m.group(2).split() if w not in ("PUBLIC", "PRIVATE", "INTERFACE"))
    resolved = {t: (d, [alias.get(x, x) for x in links]) for t, (d, links) in found.items()}
    return resolved


def closure(t, tg):
    seen, todo = set(), [t]
    while todo:
        x = todo.pop()
        for y in tg.get(x, ("", []))[1]:
            if y in tg and y not in seen:
                seen.add(y)
                todo.append(y)
    return seen


def owner_of_header(name, tg, root):
    """The target whose public header `name` ("ssm/...") is: "ssm/NAME/..." of adapters/NAME,
    a flat "ssm/X.h" of the target whose include/ folder holds it (ssm/ssm.h: the kernel)."""
    parts = name.split("/")
    if len(parts) == 2 and parts[0] == "ssm":
        return next((t for t, (d, _) in tg.items() if os.path.isfile(os.path.join(root, d, "include", name))), None)
    if len(parts) >= 3 and parts[0] == "ssm":
        folder = os.path.join("adapters", parts[1])
        return next((t for t, (d, _) in tg.items() if d == folder), None)
    return None


def check(root):
    tg = targets(root)
    bad, n = [], 0
    owners = {}
    for t, (d, _) in tg.items():
        owners.setdefault(d, t)  # the first target of a folder owns its files
    for d, t in sorted(owners.items()):
        allowed = closure(t, tg) | {t}
        # Targets of the same folder (kernel: static and shared) share their files.
        allowed |= {u for u, (e, _) in tg.items() if e == d}
        for dirpath, _, files in os.walk(os.path.join(root, d)):
            for f in sorted(files):
                if not f.endswith(SOURCES):
                    continue
                path = os.path.join(dirpath, f)
                n += 1
                for lineno, line in enumerate(open(path, errors="replace"), 1):
                    m = re.match(r'\s*#\s*include\s*"([^"]+)"', line)
                    if not m:
                        continue
                    name = m.group(1)
                    where = f"{os.path.relpath(path, root)}:{lineno}: #include \"{name}\""
                    own = owner_of_header(name, tg, root)
                    if own is not None:
                        if own not in allowed:
                            bad.append(f"{where}: {t} does not link {own}")
                        continue
                    local = os.path.realpath(os.path.join(dirpath, name))
                    top = os.path.realpath(os.path.join(root, d))
                    if not (os.path.isfile(local) and os.path.commonpath([local, top]) == top):
                        bad.append(f"{where}: not a file of {d}/ nor a public header of a linked target")
    return bad, n, len(owners)


def planted_refused(root):
    ok = True
    for rel, plant, why in PLANTED:
        with tempfile.TemporaryDirectory() as tmp:
            copy = os.path.join(tmp, "src")
            for d in ["kernel", "apps", "adapters"]:
                shutil.copytree(os.path.join(root, d), os.path.join(copy, d))
            with open(os.path.join(copy, rel), "a") as f:
                f.write("\n" + plant + "\n")
            bad, _, _ = check(copy)
            if not any(b.startswith(f"{rel}:") and plant[len("#include "):] in b for b in bad):
                print(f"check_layers: the planted {plant} in {rel} ({why}) was not refused")
                ok = False
    return ok


def main(root):
    if not planted_refused(root):
        return 1
    bad, n, t = check(root)
    for b in bad:
        print(b)
    print(f"check_layers: {t} targets, {n} files, {len(bad)} bad includes ({len(PLANTED)} planted ones refused)")
    return 1 if bad or n == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
