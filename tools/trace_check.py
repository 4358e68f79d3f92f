#!/usr/bin/env python3
"""Requirements trace checker.
Implements: REQ-TRC-001

Reads the IDs defined in spec/requirements.md (REQ-...), spec/invariants.md
(INV-...) and spec/assumptions.md (ASM-...). Scans the tree for
`Implements: ID, ...` (kernel/, adapters/, apps/, CMake files, scripts) and
`Verifies: ID, ...` (tests/, fuzz/, proofs/, spec/model/) citations; an
ID list may continue on following comment lines.

Fails (exit 1) when:
  - any ID-shaped token anywhere in the scanned files is not defined;
  - a requirement or invariant is cited by no verifying file;
  - a requirement is cited by no implementing file;
  - an ID is defined twice.
Writes the trace matrix as Markdown (--out) and JSON (--json)."""
import argparse
import json
import os
import re
import sys

ID_RE = re.compile(r"\b(REQ-[A-Z]+-\d{3}|INV-\d{2}|ASM-\d{2})\b")
SHAPE_RE = re.compile(r"\b((?:REQ|INV|ASM)-[A-Z0-9]+(?:-[A-Z0-9]+)*)\b")
CITE_RE = re.compile(r"\b(Implements|Verifies):")
SCAN_EXT = (".h", ".hpp", ".c", ".cpp", ".py", ".sh", ".txt", ".cmake", ".md", ".v", ".pml",
            ".g", ".mlw", ".json", ".yml", ".yaml")
IMPL_DIRS = ("kernel", "adapters", "apps", "scripts", ".ci", "tools", "proofs/check_proofs.py")
VERIFY_DIRS = ("tests", "fuzz", "proofs", "spec/model", "bench")
SKIP_DIRS = {"build", ".git", "corpus", "node_modules"}


def defined_ids(root):
    defs = {}
    dups = []
    for name in ("requirements.md", "invariants.md", "assumptions.md"):
        path = os.path.join(root, "spec", name)
        if not os.path.exists(path):
            continue
        for line in open(path, encoding="utf-8"):
            m = re.match(r"\|\s*((?:REQ|INV|ASM)-[A-Z0-9-]+)\s*\|\s*(.*?)\s*\|(?:\s*(.*?)\s*\|)?\s*$", line)
            if not m:
                continue
            ident, text, method = m.group(1), m.group(2), (m.group(3) or "")
            if ident in defs:
                dups.append(ident)
            defs[ident] = {"statement": text, "method": method, "file": f"spec/{name}"}
    return defs, dups


def citations(path):
    """Yields (kind, ID) for every Implements:/Verifies: citation in a file."""
    lines = open(path, encoding="utf-8", errors="replace").read().splitlines()
    k = 0
    while k < len(lines):
        m = CITE_RE.search(lines[k])
        if not m:
            k += 1
            continue
        kind = m.group(1)
        for ident in ID_RE.findall(lines[k][m.end():]):
            yield kind, ident
        # Continuation: following lines made only of comment markers, IDs and commas.
        k += 1
        while k < len(lines):
            rest = re.sub(r"^\s*(//|#|\*|/\*|;|\(\*)?\s*", "", lines[k])
            if rest and ID_RE.match(rest) and not ID_RE.sub("", rest).strip(" ,.*/)"):
                for ident in ID_RE.findall(rest):
                    yield kind, ident
                k += 1
            else:
                break


def walk(root):
    for dirpath, dirnames, files in os.walk(root):
        dirnames[:] = [d for d in dirnames if d not in SKIP_DIRS and not d.startswith("build")]
        for f in files:
            if f.endswith(SCAN_EXT) or f == "CMakeLists.txt" or f == "run":
                yield os.path.join(dirpath, f)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", default=".")
    ap.add_argument("--out", help="write the trace matrix (Markdown) here")
    ap.add_argument("--json", help="write the trace (JSON) here")
    a = ap.parse_args()
    root = os.path.abspath(a.root)
    defs, dups = defined_ids(root)
    problems = [f"{d}: defined twice" for d in dups]
    if not defs:
        problems.append("no IDs defined in spec/")
    impl = {i: set() for i in defs}
    ver = {i: set() for i in defs}
    for path in walk(root):
        rel = os.path.relpath(path, root)
        text = open(path, encoding="utf-8", errors="replace").read()
        for tok in set(SHAPE_RE.findall(text)):
            if tok not in defs:
                problems.append(f"{rel}: unknown ID {tok}")
        in_impl = rel.startswith(IMPL_DIRS) or os.path.basename(rel) == "CMakeLists.txt"
        in_ver = rel.startswith(VERIFY_DIRS)
        for kind, ident in citations(path):
            if ident not in defs:
                continue  # already reported as unknown
            if kind == "Implements" and in_impl:
                impl[ident].add(rel)
            elif kind == "Verifies" and in_ver:
                ver[ident].add(rel)
            else:
                problems.append(f"{rel}: '{kind}: {ident}' in a file that cannot {dict(Implements='implement', Verifies='verify')[kind]}")
    for ident in sorted(defs):
        if ident.startswith(("REQ-", "INV-")) and not ver[ident]:
            problems.append(f"{ident}: nothing verifies it")
        if ident.startswith("REQ-") and not impl[ident]:
            problems.append(f"{ident}: nothing implements it")
    rows = []
    for ident in sorted(defs):
        rows.append({"id": ident, "statement": defs[ident]["statement"], "method": defs[ident]["method"],
                     "implemented_by": sorted(impl[ident]), "verified_by": sorted(ver[ident])})
    if a.out:
        with open(a.out, "w", encoding="utf-8") as f:
            f.write("# Trace matrix\n\n| ID | Method | Implemented by | Verified by |\n|---|---|---|---|\n")
            for r in rows:
                f.write(f"| {r['id']} | {r['method']} | {'<br>'.join(r['implemented_by']) or '-'} | "
                        f"{'<br>'.join(r['verified_by']) or '-'} |\n")
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump({"rows": rows, "problems": sorted(set(problems))}, f, indent=1, sort_keys=True)
    for p in sorted(set(problems)):
        print("trace:", p)
    n_req = sum(1 for i in defs if i.startswith("REQ-"))
    n_inv = sum(1 for i in defs if i.startswith("INV-"))
    print(f"trace: {n_req} requirements, {n_inv} invariants, "
          f"{sum(1 for i in defs if i.startswith('ASM-'))} assumptions, {len(set(problems))} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
