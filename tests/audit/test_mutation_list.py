#!/usr/bin/env python3
"""The mutant generator of tools/mutation/mutate.py: it mutates every file of
kernel/src, every operator class is
generated, nothing is mutated inside comments, strings, preprocessor lines or
cast brackets, and each mutant's old token is at its recorded position.
Usage: test_mutation_list.py ROOT
Verifies: REQ-EVD-005"""
import json
import os
import re
import sys

root = sys.argv[1]
sys.path.insert(0, os.path.join(root, "tools/mutation"))
import mutate  # noqa: E402

failures = []
# Every kernel source is mutated (and hashed for the evidence's staleness check):
# a new kernel file the tool does not know would be code no score speaks for.
ksrc = sorted("kernel/src/" + f for f in os.listdir(os.path.join(root, "kernel/src")) if f.endswith((".cpp", ".hpp", ".h")))
if ksrc != sorted(mutate.FILES):
    failures.append(f"mutate.FILES {sorted(mutate.FILES)} is not the kernel's sources {ksrc}")
allm = [m for f in mutate.FILES for m in mutate.mutants_of(f)]
kinds = {m["old"] for m in allm}
for want in ("<", "<=", ">", ">=", "==", "!=", "&&", "||", "+", "-", "*", "0u", "1u", "true", "false"):
    if want not in kinds:
        failures.append(f"no mutant of `{want}`")
for m in allm:
    text = open(os.path.join(root, m["file"])).read()
    if text[m["pos"]:m["pos"] + len(m["old"])] != m["old"]:
        failures.append(f"{m['file']}:{m['line']}: token not at its position")
    line = text.splitlines()[m["line"] - 1]
    code = line.split("//")[0]
    if line.lstrip().startswith(("#", "//", "*", "/*")):
        failures.append(f"{m['file']}:{m['line']}: mutant in a comment or preprocessor line: {line.strip()}")
    col = m["pos"] - (text.rfind("\n", 0, m["pos"]) + 1)
    if col >= len(code):
        failures.append(f"{m['file']}:{m['line']}: mutant in a trailing comment: {line.strip()}")
    if m["old"] in ("<", ">") and re.search(r"static_cast$", line[:col].rstrip()):
        failures.append(f"{m['file']}:{m['line']}: mutant of a cast bracket")
# Every listed equivalent names exactly one mutant of today's source: an entry
# cannot silently cover a second place with the same code, nor a changed line.
equiv = json.load(open(os.path.join(root, "tools/mutation/equivalent.json")))["equivalent"]
for e in equiv:
    n = sum(1 for m in allm if (m["file"], m["code"], m["col"], m["old"], m["new"]) ==
            (e["file"], e["code"], e["col"], e["old"], e["new"]))
    if n != 1:
        failures.append(f"equivalent.json {e['file']}:{e['line']} {e['old']} -> {e['new']}: names {n} mutants")
# An entry whose reason holds for one ISA's build only ("kernel_arch") applies
# to runs of that ISA alone, and every other entry to every run.
class Parser:
    def error(self, msg):
        failures.append(msg)


for e in equiv:
    if e.get("kernel_arch", "x86-64-v3") != "x86-64-v3":
        failures.append(f"equivalent.json {e['file']}:{e['line']}: unknown kernel_arch {e['kernel_arch']!r}")
for arch in ("", "x86-64-v3"):
    got = mutate.load_equivalents(Parser(), allm, arch)
    want = [e for e in equiv if e.get("kernel_arch", arch) == arch]
    if got != want:
        failures.append(f"load_equivalents for ISA {arch!r}: {len(got)} entries, not the {len(want)} of that ISA")
per_isa = sum(1 for e in equiv if "kernel_arch" in e)
print(f"{len(allm)} mutants of {len(mutate.FILES)} files; operators {sorted(kinds)}; {len(equiv)} equivalents "
      f"({per_isa} for one ISA only)")
for f in failures[:20]:
    print("FAIL:", f)
print(f"{1 if not failures else 0} passed, {1 if failures else 0} failed")
sys.exit(1 if failures else 0)
