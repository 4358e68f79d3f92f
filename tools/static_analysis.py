#!/usr/bin/env python3
"""Static analysis of the kernel with dispositions, and counts for the adapters.

Runs cppcheck and clang-tidy on kernel/src and compares every finding with
kernel/static_analysis.json: a kernel finding without a disposition fails, and
so does a disposition that matches no finding (it would hide a future one).
With --adapters, cppcheck also runs on adapters/ and apps/ and the findings are
listed with counts per check (not gated).

  static_analysis.py --build BUILD [--adapters] [--json OUT]

BUILD holds compile_commands.json (for clang-tidy). Exit 0 when every kernel
finding is dispositioned, 1 otherwise, 2 when a tool is missing.
Implements: REQ-EVD-004
"""
import argparse
import collections
import json
import os
import re
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CPPCHECK = ["cppcheck", "--enable=warning,style,performance,portability", "--std=c++17", "--language=c++",
            "--inline-suppr", "--quiet", "-Ikernel/include", "--template={file}:{line}: {severity}: {id}: {message}"]


def tidy_checks():
    """The Checks of the root .clang-tidy (one list for editors, CI and the evidence)."""
    for line in open(os.path.join(ROOT, ".clang-tidy")):
        m = re.match(r"\s*Checks:\s*'([^']*)'", line)
        if m:
            return ",".join(c for c in m.group(1).split(",") if c != "-*")
    raise SystemExit("static_analysis: .clang-tidy has no Checks line")


TIDY_CHECKS = tidy_checks()


def sources(folder, exts=(".cpp",)):
    out = []
    for d, _, files in os.walk(os.path.join(ROOT, folder)):
        out += [os.path.relpath(os.path.join(d, f), ROOT) for f in files if f.endswith(exts)]
    return sorted(out)


def cppcheck(files, extra=()):
    r = subprocess.run(CPPCHECK + list(extra) + files, cwd=ROOT, capture_output=True, text=True, timeout=1200)
    found = []
    for line in r.stderr.splitlines():
        m = re.match(r"^(\S+?):(\d+): (\w+): (\w+): (.*)$", line)
        if m:
            found.append({"tool": "cppcheck", "file": m.group(1), "line": int(m.group(2)), "severity": m.group(3),
                          "id": m.group(4), "message": m.group(5)})
    return found


def clang_tidy(build, files):
    r = subprocess.run(["clang-tidy-14", "-p", build, f"--checks=-*,{TIDY_CHECKS}", "--quiet"] +
                       [os.path.join(ROOT, f) for f in files], cwd=ROOT, capture_output=True, text=True, timeout=1200)
    found = []
    for line in r.stdout.splitlines():
        m = re.match(r"^(\S+?):(\d+):\d+: (warning|error): (.*) \[([\w.,-]+)\]$", line)
        if m:
            found.append({"tool": "clang-tidy", "file": os.path.relpath(m.group(1), ROOT), "line": int(m.group(2)),
                          "severity": m.group(3), "id": m.group(5), "message": m.group(4)})
    uniq = {(f["file"], f["line"], f["id"], f["message"]): f for f in found}
    return [uniq[k] for k in sorted(uniq)]


def disposition_of(finding, dispositions):
    for k, d in enumerate(dispositions):
        if (d["tool"] == finding["tool"] and d["id"] == finding["id"] and d["file"] == finding["file"]
                and re.search(r"\b" + re.escape(d["match"]) + r"\b", finding["message"])):
            return k
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", required=True, help="build folder with compile_commands.json")
    ap.add_argument("--dispositions", default=os.path.join(ROOT, "kernel/static_analysis.json"))
    ap.add_argument("--adapters", action="store_true", help="also count cppcheck findings in adapters/ and apps/")
    ap.add_argument("--json", help="write the findings and their dispositions here")
    a = ap.parse_args()
    for tool in ("cppcheck", "clang-tidy-14"):
        if not shutil.which(tool):
            print(f"static analysis: {tool} is not installed (scripts/setup.sh core)", file=sys.stderr)
            return 2
    cc = os.path.join(a.build, "compile_commands.json")
    if not os.path.isfile(cc):
        print(f"static analysis: {cc}: no compile_commands.json (configure the build first)", file=sys.stderr)
        return 2
    dispositions = json.load(open(a.dispositions))["dispositions"]
    kernel_files = sources("kernel/src")
    findings = cppcheck(kernel_files) + clang_tidy(a.build, kernel_files)
    used = set()
    undispositioned = []
    for f in findings:
        k = disposition_of(f, dispositions)
        if k is None:
            undispositioned.append(f)
        else:
            used.add(k)
            f["disposition"] = dispositions[k]["reason"]
    stale = [d for k, d in enumerate(dispositions) if k not in used]
    for f in findings:
        tag = "dispositioned" if "disposition" in f else "UNDISPOSITIONED"
        print(f"{f['file']}:{f['line']}: {f['tool']} {f['id']}: {f['message']} [{tag}]")
    for d in stale:
        print(f"stale disposition (matches no finding): {d['tool']} {d['id']} {d['file']} '{d['match']}'")
    report = {"kernel": {"cppcheck_version": subprocess.run(["cppcheck", "--version"], capture_output=True, text=True).stdout.strip(),
                         "clang_tidy_checks": TIDY_CHECKS, "findings": findings,
                         "undispositioned": len(undispositioned), "stale_dispositions": stale}}
    if a.adapters:
        files = sources("adapters") + sources("apps")
        af = cppcheck(files, ["-Iadapters/config/include", "-Iadapters/robots/include", "-Iadapters/perception/include",
                              "-Iadapters/sim/include", "-Iadapters/reference/include"])
        counts = collections.Counter(f["id"] for f in af)
        report["adapters"] = {"tool": "cppcheck", "files": len(files), "findings": af,
                              "counts": dict(sorted(counts.items())),
                              "clang_tidy": "not run on adapters (Eigen and OpenCV headers make it slow; kernel only)"}
        print(f"adapters: {len(af)} cppcheck findings in {len(files)} files: " +
              ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    if a.json:
        with open(a.json + ".tmp", "w") as fh:
            json.dump(report, fh, indent=1, sort_keys=True)
        os.replace(a.json + ".tmp", a.json)
    n_bad = len(undispositioned) + len(stale)
    print(f"static analysis: {len(findings)} kernel findings, {len(findings) - len(undispositioned)} dispositioned; "
          f"{len(findings) - len(undispositioned)} passed, {n_bad} failed")
    return 1 if n_bad else 0


if __name__ == "__main__":
    sys.exit(main())
