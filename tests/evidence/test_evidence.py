#!/usr/bin/env python3
"""The evidence bundle in quick mode (REQ-EVD-001, REQ-EVD-002).

Runs `ssm evidence examples/paper/scenario_a.json --quick` twice; checks that
the two index.json files are byte-identical, that every requirement row has a
verdict, that the failures listed are the expected finding (the paper's
compensation values do not cover the body model) and nothing else, and takes a
headless Chromium screenshot of report.html that must not be blank.
Usage: test_evidence.py SSM CONFIG BUILD
Verifies: REQ-EVD-001, REQ-EVD-002
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

from PIL import Image

VERDICTS = {"PASS", "PARTIAL", "NOT RUN", "FAIL"}


def main():
    ssm, config, build = sys.argv[1:4]
    tmp = tempfile.mkdtemp(prefix="ssm_evidence_")
    try:
        outs = []
        procs = []
        for k in (1, 2):  # both at once: the same inputs, concurrently
            out = os.path.join(tmp, f"run{k}")
            outs.append(out)
            procs.append(subprocess.Popen([ssm, "evidence", config, "--out", out, "--quick", "--build", build,
                                           "--coverage-build", os.path.join(tmp, "none"), "--fuzz-build", os.path.join(tmp, "none")],
                                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
        results = [p.communicate() + (p.returncode,) for p in procs]
        for out, (so, se, rc) in zip(outs, results):
            print(so)
            if rc not in (0, 1) or not os.path.exists(os.path.join(out, "index.json")):
                print(se[-3000:])
                return 1
            if "ssm evidence: requirements trace" not in se:
                print("no progress on standard error")
                return 1
        a = open(os.path.join(outs[0], "index.json"), "rb").read()
        b = open(os.path.join(outs[1], "index.json"), "rb").read()
        failures = []
        if a != b:
            failures.append("the two index.json files differ")
        ix = json.loads(a)
        reqs = [r for r in ix["trace"]["rows"] if r["id"].startswith("REQ-")]
        if len(reqs) < 60:
            failures.append(f"only {len(reqs)} requirement rows")
        for r in reqs:
            if r["verdict"] not in VERDICTS:
                failures.append(f"{r['id']}: verdict {r['verdict']!r}")
            for v in r["verified_by"]:
                if v["verdict"] not in {"PASS", "NOT RUN", "FAIL"}:
                    failures.append(f"{r['id']}: {v['file']}: verdict {v['verdict']!r}")
        passed = sum(1 for r in reqs if r["verdict"] == "PASS")
        if passed < 20:
            failures.append(f"only {passed} requirements passed in quick mode")
        if ix["failed"] != ["verify: compensation-coverage"]:
            failures.append(f"unexpected failures: {ix['failed']}")
        for key in ("config", "matrices", "iso15066", "verify", "tests", "coverage", "fuzz", "static_analysis",
                    "kernel_audits", "source", "tools", "proofs", "scenario"):
            if key not in ix:
                failures.append(f"index.json has no {key}")
        if not ix["static_analysis"]["cppcheck"]["version"].startswith("Cppcheck"):
            failures.append("cppcheck did not run")
        if "findings" not in ix["static_analysis"]["clang_tidy"]:
            failures.append("clang-tidy did not run")
        if ix["kernel_audits"]["allocation_free_symbols"] != "PASS" or ix["kernel_audits"]["stack_usage"] != "PASS":
            failures.append("kernel audits not passed")
        report = os.path.join(outs[0], "report.html")
        text = open(report, encoding="utf-8").read()
        if "src=\"http" in text or "href=\"http" in text:
            failures.append("report.html is not self-contained")
        png = os.path.join(tmp, "report.png")
        chromium = shutil.which("chromium") or shutil.which("chromium-browser")
        if not chromium:
            failures.append("no chromium on PATH (scripts/setup.sh browser)")
        else:
            subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--window-size=1280,2400",
                            f"--screenshot={png}", "file://" + report], check=True, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, timeout=120)
            img = Image.open(png).convert("RGB")
            ink = sum(1 for p in img.getdata() if p != (255, 255, 255))
            colours = len(set(img.getdata()))
            print(f"report.html screenshot: {img.width}x{img.height}, {ink} non-white pixels, {colours} colours")
            if ink < 0.03 * img.width * img.height or colours < 30:
                failures.append("report.html renders blank")
        for f in failures:
            print("FAIL", f)
        return 1 if failures else 0
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
