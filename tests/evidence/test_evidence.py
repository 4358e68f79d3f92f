#!/usr/bin/env python3
"""The evidence bundle in quick mode (REQ-EVD-001, REQ-EVD-002, REQ-EVD-003).

Runs `ssm evidence examples/paper/scenario_a.json --quick` three times at once,
twice by a relative path and once by an absolute, differently spelled one;
checks that the index.json files are byte-identical, that every requirement row
has a verdict, that the failures listed are the expected finding (the paper's
compensation values do not cover the body model) and nothing else, that the
verdict is FAIL with quick mode listed as not run, that the build identity and
the copied inputs are there, and takes a headless Chromium screenshot of
report.html that must not be blank. Then: a cell that passes every check in
quick mode is INCOMPLETE (exit 3), never PASS; a build folder that does not
exist is a usage error (exit 2); a configured build without tests is INCOMPLETE.
Usage: test_evidence.py SSM CONFIG BUILD
Verifies: REQ-EVD-001, REQ-EVD-002, REQ-EVD-003
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

from PIL import Image

VERDICTS = {"PASS", "PARTIAL", "NOT RUN", "FAIL", "NOT IN BUILD"}


def main():
    ssm, config, build = sys.argv[1:4]
    tmp = tempfile.mkdtemp(prefix="ssm_evidence_")
    try:
        outs = []
        procs = []
        root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        computed = os.path.join(root, "examples/sim/computed_cell.json")
        spelled = os.path.join(os.path.dirname(os.path.abspath(config)), "..", "paper", os.path.basename(config))
        none = ["--coverage-build", os.path.join(tmp, "none"), "--fuzz-build", os.path.join(tmp, "none")]
        for k, cfg in enumerate([config, config, spelled, computed]):  # at once: the same inputs, concurrently
            out = os.path.join(tmp, f"run{k}")
            outs.append(out)
            procs.append(subprocess.Popen([ssm, "evidence", cfg, "--out", out, "--quick", "--build", build] + none,
                                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
        results = [p.communicate() + (p.returncode,) for p in procs]
        for k, (out, (so, se, rc)) in enumerate(zip(outs, results)):
            print(so)
            want = 3 if k == 3 else 1
            if rc != want or not os.path.exists(os.path.join(out, "index.json")):
                print(f"exit {rc}, expected {want}")
                print(se[-3000:])
                return 1
            if "ssm evidence: requirements trace" not in se:
                print("no progress on standard error")
                return 1
        a = open(os.path.join(outs[0], "index.json"), "rb").read()
        failures = []
        for k in (1, 2):
            if open(os.path.join(outs[k], "index.json"), "rb").read() != a:
                failures.append(f"index.json of run {k} differs from run 0" + (" (absolute path)" if k == 2 else ""))
        ix = json.loads(a)
        hl = ix["headline"]
        if hl["verdict"] != "FAIL" or not any("quick mode" in n for n in hl["not_run"]):
            failures.append(f"scenario_a quick: headline {hl}")
        for n in ("coverage", "fuzz"):
            if ix[n]["verdict"] != "NOT RUN":
                failures.append(f"{n}: {ix[n]['verdict']} without results")
        if len(ix["identity"]["ssm"]["sha256"]) != 64 or "kernel_compile_commands" not in ix["identity"]:
            failures.append(f"no build identity: {ix['identity']}")
        if "-ffp-contract=off" not in ix["identity"].get("build", {}).get("kernel_compile_flags", ""):
            failures.append("kernel flags not recorded")
        if [i["role"] for i in ix["inputs"]] != ["config"] or not os.path.isfile(os.path.join(outs[0], ix["inputs"][0]["file"])):
            failures.append(f"inputs not copied: {ix['inputs']}")
        if any(s in a.decode() for s in ("/work/", root, tmp, os.path.basename(tmp))):
            failures.append("index.json holds an absolute path")
        ix3 = json.load(open(os.path.join(outs[3], "index.json")))
        if ix3["headline"]["verdict"] != "INCOMPLETE" or ix3["failed"]:
            failures.append(f"a passing cell in quick mode: {ix3['headline']} (failed {ix3['failed']})")
        r = subprocess.run([ssm, "evidence", config, "--out", os.path.join(tmp, "x"), "--build", os.path.join(tmp, "nope")],
                           capture_output=True, text=True)
        if r.returncode != 2 or "no such build directory" not in r.stderr or os.path.exists(os.path.join(tmp, "x")):
            failures.append(f"missing --build: exit {r.returncode}, {r.stderr.strip()}")
        notests = os.path.join(tmp, "notests")
        subprocess.run(["cmake", "-S", root, "-B", notests, "-DSSM_BUILD_TESTS=OFF", "-DSSM_BUILD_ADAPTERS=OFF",
                        "-DSSM_BUILD_BENCH=OFF"], check=True, capture_output=True)
        r = subprocess.run([ssm, "evidence", computed, "--out", os.path.join(tmp, "y"), "--quick", "--build", notests] + none,
                           capture_output=True, text=True)
        print(r.stdout)
        if r.returncode != 3 or "no tests ran" not in r.stdout:
            failures.append(f"build without tests: exit {r.returncode}: {r.stdout[-800:]} {r.stderr[-800:]}")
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
                    "kernel_audits", "source", "tools_at_report_time", "proofs", "scenario", "identity", "inputs", "headline",
                    "mutation"):
            if key not in ix:
                failures.append(f"index.json has no {key}")
        if not ix["static_analysis"].get("kernel", {}).get("cppcheck_version", "").startswith("Cppcheck"):
            failures.append("cppcheck did not run")
        if ix["static_analysis"]["verdict"] != "PASS" or "adapters" not in ix["static_analysis"]:
            failures.append(f"static analysis: {ix['static_analysis'].get('verdict')}")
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
