#!/usr/bin/env python3
"""The evidence verdict never overstates (REQ-EVD-003): on a synthetic index in
which everything ran and passed the headline is PASS (so PASS is reachable),
and each missing piece alone turns it into INCOMPLETE, each failure into FAIL.
A mutation result of other kernel sources is STALE, and so is one of another
kernel ISA than the bundle's, and a latency measurement of other pipeline
sources.
Also: a URDF cell's bundle copies the URDF and every collision mesh, and the
copy loads with the same configuration hash.
And every file that verifies a requirement maps to a ctest entry this build
registers (a verifying file under a name the map does not know would be NOT
RUN for ever), unless all its requirements are outside this build's scope.
Usage: test_headline.py SSM BUILD
Verifies: REQ-EVD-003, REQ-EVD-005 (a mutation result of other kernel sources or of another ISA is STALE), REQ-EVD-006 (so is a
latency measurement of other pipeline sources)"""
import copy
import json
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import evidence  # noqa: E402

ssm, build = sys.argv[1], sys.argv[2]
failures = []

# Every verifying file runs under a registered ctest name.
import re  # noqa: E402
listed = subprocess.run(["ctest", "-N", "--test-dir", build], capture_output=True, text=True).stdout
registered = set(re.findall(r"Test\s+#\d+: (\S+)", listed))
if len(registered) < 10:
    failures.append(f"ctest -N in {build} lists {len(registered)} tests")
rows_json = tempfile.mktemp(suffix=".json")
subprocess.run([sys.executable, os.path.join(ROOT, "tools/trace_check.py"), "--root", ROOT, "--json", rows_json], capture_output=True)
rows = json.load(open(rows_json))["rows"]
os.remove(rows_json)
options = evidence.cache_options(build)
checked = 0
for v in sorted({v for r in rows for v in r["verified_by"]}):
    missing = [n for n in evidence.test_names(v) if n not in registered]
    if not missing:
        checked += 1
        continue
    conds = [evidence.BUILD_CONDITION.search(r["statement"]) for r in rows if v in r["verified_by"]]
    if all(c and not options.get(c.group(1), False) for c in conds):
        continue  # e.g. the capture test of a build without the RealSense SDK
    failures.append(f"{v} verifies requirements but its test {', '.join(missing)} is not registered in {build}")
if checked < 30:
    failures.append(f"only {checked} verifying files map to registered tests")
complete = {
    "mode": "full",
    "tests": {"test_monitor": {"verdict": "PASS"}, "proofs": {"verdict": "PASS"}},
    "trace": {"rows": [{"id": "REQ-KER-001", "verdict": "PASS"}, {"id": "REQ-KER-002", "verdict": "PASS"},
                       {"id": "INV-01", "verdict": "n/a"}]},
    "verify": {"checks": [{"check": "kernel-reference", "verdict": "PASS"}]},
    "coverage": {"verdict": "PASS"}, "fuzz": {"verdict": "PASS"}, "proofs": {"verdict": "PASS"},
    "identity": {"incomplete": []}, "failed": [],
}
got = evidence.headline(complete)["verdict"]
if got != "PASS":
    failures.append(f"complete index: {got}")


def expect(name, change, want):
    ix = copy.deepcopy(complete)
    change(ix)
    hl = evidence.headline(ix)
    ok = hl["verdict"] == want
    print(f"{name}: {hl['verdict']} {hl['not_run'] or hl['failed']}" + ("" if ok else f"  (expected {want})"))
    if not ok:
        failures.append(name)


expect("quick mode", lambda ix: ix.update(mode="quick"), "INCOMPLETE")
expect("no tests", lambda ix: ix.update(tests={}), "INCOMPLETE")
expect("a test not run", lambda ix: ix["tests"].update(test_x={"verdict": "NOT RUN"}), "INCOMPLETE")
expect("a requirement not run", lambda ix: ix["trace"]["rows"].append({"id": "REQ-" + "X", "verdict": "NOT RUN"}), "INCOMPLETE")
expect("a requirement unverified", lambda ix: ix["trace"]["rows"].append({"id": "REQ-" + "Y", "verdict": "NO VERIFICATION"}), "INCOMPLETE")
expect("a requirement partly verified", lambda ix: ix["trace"]["rows"].append({"id": "REQ-" + "Z", "verdict": "PARTIAL"}), "INCOMPLETE")
expect("a requirement outside the build", lambda ix: ix["trace"]["rows"].append(
    {"id": "REQ-" + "W", "verdict": "NOT IN BUILD", "build_condition": "SSM_WITH_X"}), "PASS")
ix = copy.deepcopy(complete)
ix["trace"]["rows"].append({"id": "REQ-" + "W", "verdict": "NOT IN BUILD", "build_condition": "SSM_WITH_X"})
if evidence.headline(ix)["scope"] != ["REQ-" + "W is outside this build (-DSSM_WITH_X=OFF)"]:
    failures.append(f"scope not stated: {evidence.headline(ix)}")
# The spec's build condition is what the evidence reads, and an OFF build puts it out of scope.
spec = open(os.path.join(ROOT, "spec/requirements.md"), encoding="utf-8").read()
row = next(line for line in spec.splitlines() if line.startswith("| REQ-PER-007 "))
m = evidence.BUILD_CONDITION.search(row)
if not m or m.group(1) != "SSM_WITH_REALSENSE":
    failures.append(f"REQ-PER-007 has no build condition the evidence reads: {row[:120]}")
tmpc = tempfile.mkdtemp(prefix="ssm_cache_")
with open(os.path.join(tmpc, "CMakeCache.txt"), "w") as f:
    f.write("SSM_WITH_REALSENSE:BOOL=OFF\nSSM_BUILD_TESTS:BOOL=ON\n")
if evidence.cache_options(tmpc) != {"SSM_WITH_REALSENSE": False, "SSM_BUILD_TESTS": True}:
    failures.append(f"cache options: {evidence.cache_options(tmpc)}")
# REQ-PER-014 (capture --live) likewise; REQ-PER-015 (publish_png, its part in every build) is not scoped.
rows, _, _ = evidence.trace({}, evidence.cache_options(tmpc))
for rid, want in (("REQ-PER-007", "NOT IN BUILD"), ("REQ-PER-014", "NOT IN BUILD"), ("REQ-PER-015", "NOT RUN")):
    got = [r for r in rows if r["id"] == rid]
    if not got or got[0]["verdict"] != want:
        failures.append(f"{rid} in a build without the SDK: {got}")
rows, _, _ = evidence.trace({}, {"SSM_WITH_REALSENSE": True})
for rid in ("REQ-PER-007", "REQ-PER-014"):
    got = [r for r in rows if r["id"] == rid]
    if not got or got[0]["verdict"] != "NOT RUN":
        failures.append(f"{rid} in a build with the SDK and no test run: {got}")
shutil.rmtree(tmpc)
expect("a verify check skipped", lambda ix: ix["verify"]["checks"].append({"check": "c", "verdict": "SKIP"}), "INCOMPLETE")
expect("no verify checks", lambda ix: ix["verify"].update(checks=[]), "INCOMPLETE")
for key in ("coverage", "fuzz", "proofs"):
    expect(f"{key} not run", lambda ix, k=key: ix.update({k: {"verdict": "NOT RUN", "detail": "x"}}), "INCOMPLETE")
expect("identity missing", lambda ix: ix["identity"].update(incomplete=["no build_info.json"]), "INCOMPLETE")
expect("a failure", lambda ix: ix.update(failed=["test: test_monitor"]), "FAIL")
expect("a failure while incomplete", lambda ix: ix.update(failed=["x"], mode="quick"), "FAIL")

# The bundle's inputs of a URDF cell: the URDF and its meshes, copied so that
# the copy loads with the same hash.
tmp = tempfile.mkdtemp(prefix="ssm_inputs_")
try:
    cell = os.path.join(ROOT, "examples/urdf/ur5_cell.json")
    j = json.loads(subprocess.run([ssm, "matrix", cell, "--format", "json"], capture_output=True, text=True, check=True).stdout)
    roles = [i["role"] for i in j["inputs"]]
    if roles[:2] != ["config", "urdf"] or roles.count("mesh") < 5:
        failures.append(f"UR5 cell inputs: {roles}")
    rows, config = evidence.copy_inputs(j["inputs"], os.path.join(tmp, "inputs"))
    for r in rows:
        if not os.path.isfile(os.path.join(tmp, r["file"])):
            failures.append(f"not copied: {r['file']}")
    k = json.loads(subprocess.run([ssm, "matrix", config, "--format", "json"], cwd=tmp, capture_output=True, text=True,
                                  check=True).stdout)
    if k["config_hash"] != j["config_hash"] or any(os.path.isabs(i["path"]) and not i["path"].startswith(tmp)
                                                    for i in k["inputs"]):
        failures.append(f"the copy does not load the same cell: {k['config_hash']} vs {j['config_hash']}, {k['inputs']}")
    print(f"UR5 cell: {len(rows)} input files copied, the copy loads with the same hash")
finally:
    shutil.rmtree(tmp, ignore_errors=True)

# A committed result counts only for the sources it ran: one recorded for other
# sources (or recording none) is STALE, its own verdict kept apart; none is NOT
# RUN. The mutation run (REQ-EVD-005) of the kernel, the latency measurement
# (REQ-EVD-006) of the pipeline.
sys.path.insert(0, os.path.join(ROOT, "tools/mutation"))
sys.path.insert(0, os.path.join(ROOT, "tools/online"))
import measure_latency  # noqa: E402
import mutate  # noqa: E402


def check_staleness(what, result_of, sha_now, rec):
    tmp = tempfile.mkdtemp(prefix="ssm_committed_")
    try:
        res = os.path.join(tmp, "results.json")
        for name, sha, want in (("today's sources", sha_now, "PASS"), ("other sources", "0" * 64, "STALE"),
                                ("no hash recorded", None, "STALE")):
            r = dict(rec, verdict="PASS")
            if sha is not None:
                r["files_sha256"] = sha
            json.dump(r, open(res, "w"))
            got = result_of(res, ROOT)
            if got["verdict"] != want or (want == "STALE" and got.get("verdict_of_run") != "PASS"):
                failures.append(f"{what} result of {name}: {got.get('verdict')} (want {want})")
        if result_of(os.path.join(tmp, "none.json"), ROOT)["verdict"] != "NOT RUN":
            failures.append(f"no {what} result is not NOT RUN")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


check_staleness("mutation", evidence.mutation_result, mutate.sources_sha256(ROOT),
                {"score": 1.0, "build": ["-DSSM_KERNEL_ARCH="]})


# A mutation run counts only for the kernel ISA it built (REQ-EVD-005): the
# record of the baseline is STALE for a bundle of an x86-64-v3 kernel, and the
# other way round, and so is one that does not say; each ISA has its own record.
def check_isa():
    tmp = tempfile.mkdtemp(prefix="ssm_isa_")
    try:
        res = os.path.join(tmp, "results.json")
        for built, arch, want in (("", "", "PASS"), ("x86-64-v3", "x86-64-v3", "PASS"), ("", "x86-64-v3", "STALE"),
                                  ("x86-64-v3", "", "STALE"), (None, "", "STALE")):
            r = {"score": 1.0, "verdict": "PASS", "files_sha256": mutate.sources_sha256(ROOT)}
            if built is not None:
                r["build"] = ["-G", "Ninja", f"-DSSM_KERNEL_ARCH={built}"]
            json.dump(r, open(res, "w"))
            got = evidence.mutation_result(res, ROOT, arch)
            if got["verdict"] != want or (want == "STALE" and got.get("verdict_of_run") != "PASS"):
                failures.append(f"mutation run for ISA {built!r}, bundle for {arch!r}: {got.get('verdict')} (want {want})")
        for version, arch in (("ssm 0.1.0 (kernel ABI 6, x86-64-v3, 4 lanes)", "x86-64-v3"),
                              ("ssm 0.1.0 (kernel ABI 6, x86-64, 2 lanes)", "")):
            if evidence.kernel_arch(version) != arch or not evidence.MUTATION_RECORDS[arch].startswith("tools/mutation/"):
                failures.append(f"{version!r} is not the ISA {arch!r}")
        if evidence.MUTATION_RECORDS[""] == evidence.MUTATION_RECORDS["x86-64-v3"]:
            failures.append("both ISAs share one mutation record")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


check_isa()
check_staleness("latency", evidence.latency_result, measure_latency.sources_sha256(ROOT),
                {"capture_to_applied": {"samples": 10000}, "ssm_built_by_tool": True})


# A latency run counts only for a binary the tool built from the sources
# (REQ-EVD-006): one measured with --ssm, or a record that does not say, is STALE.
def check_latency_binary():
    tmp = tempfile.mkdtemp(prefix="ssm_latency_bin_")
    try:
        res = os.path.join(tmp, "latency.json")
        for built, want in ((True, "PASS"), (False, "STALE"), (None, "STALE")):
            r = {"verdict": "PASS", "files_sha256": measure_latency.sources_sha256(ROOT)}
            if built is not None:
                r["ssm_built_by_tool"] = built
            json.dump(r, open(res, "w"))
            got = evidence.latency_result(res, ROOT)
            if got["verdict"] != want or (want == "STALE" and got.get("verdict_of_run") != "PASS"):
                failures.append(f"latency record built by the tool {built!r}: {got.get('verdict')} (want {want})")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


check_latency_binary()
for f in failures:
    print("FAIL:", f)
print(f"{14 + 2 + 2 + 1 + 1 - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
