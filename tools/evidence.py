#!/usr/bin/env python3
"""Certification evidence for one cell configuration and this build (`ssm evidence`).

Collects into OUT: the configuration and its hash, the separation matrices, the
ISO/TS 15066 term audit, `ssm verify` (compensation coverage included), the
requirements trace with a verdict per requirement from the tests, properties,
fuzz targets and proofs that verify it, the test results, kernel coverage
(gcovr), proof status, the committed mutation and online latency runs (STALE
when they ran other sources than this tree's; the mutation record is the one of
the kernel's ISA, STALE when it built another), static analysis of the kernel (cppcheck, clang-tidy,
the strict warning set), the allocation-free and stack-usage audits, tool and
compiler versions, the source commit and the scenario plots; as a
self-contained report.html and a deterministic index.json (no times, no
absolute paths inside it: the same inputs give the same bytes, however the
configuration's path was spelled; the run date is in run.json beside it).

  evidence.py CONFIG --out DIR --ssm SSM --build BUILD [--quick] [--coverage-build DIR]
              [--fuzz-build DIR] [--expect-hash HASH]

The headline is PASS only when every requirement has a verifying artifact that
ran in this bundle and passed, every ssm verify check passed, all tests ran,
and coverage, fuzzing (of this source state) and the proofs ran and passed;
FAIL when anything failed; otherwise INCOMPLETE with what did not run. --quick
runs the fast kernel tests only and is never PASS. Exit 0 PASS, 1 FAIL,
2 usage error (no such configuration or build), 3 INCOMPLETE.
Every input file (configuration, URDF, meshes) is copied into DIR/inputs and
everything runs on that copy.
Implements: REQ-EVD-001, REQ-EVD-002, REQ-EVD-003, REQ-EVD-006, REQ-PER-008
"""
import argparse
import base64
import datetime
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import source_state  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
QUICK_TESTS = ["test_paper_tables", "test_config_validation", "test_monitor", "test_properties", "test_c_api",
               "test_alloc_trap", "audit_kernel_symbols", "audit_kernel_stack", "audit_kernel_includes",
               "audit_kernel_flags", "audit_trace", "audit_config_schema", "test_iso15066", "test_cell_config",
               "test_fk", "test_channel"]
# Tests whose printed figures the report shows (the online pipeline, spec/channel.md).
MEASURING_TESTS = ("test_online", "test_channel_faults")
# Which ctest entries run a verifying file (others: the file's stem).
FILE_TESTS = {
    "tests/property/test_properties.cpp": ["test_properties"],
    "tests/property/test_mode_model.cpp": ["test_properties"],
    "tests/property/test_channel_model.cpp": ["test_properties"],
    "tests/c_api/test_c99.c": ["test_c_api"],
    "tests/audit/check_flags.py": ["audit_kernel_flags"],
    "tests/audit/check_includes.py": ["audit_kernel_includes"],
    "tests/audit/check_format.py": ["audit_format"],
    "tests/audit/check_layers.py": ["audit_layers"],
    "tests/audit/check_function_length.py": ["audit_function_length"],
    "tests/audit/check_schema.py": ["audit_config_schema"],
    "tests/audit/check_stack.py": ["audit_kernel_stack"],
    "tests/audit/check_symbols.py": ["audit_kernel_symbols"],
    "tests/trace/test_trace_check.py": ["test_trace_checker"],
    "tests/sim/test_sim.cpp": ["test_sim", "test_sim_ground_truth"],
    "proofs/check_proofs.py": ["proofs"],
    "tests/evidence/test_headline.py": ["test_evidence_headline"],
    "tests/robustness/robustness.py": ["test_robustness"],
    "tests/install/test_install_ssm.sh": ["test_install_ssm"],
    "tests/install/test_install_python.sh": ["test_install_python"],
    "tests/python/test_ssm_kernel.py": ["test_install_python"],
    "tests/python/test_naoqi_channel.py": ["test_install_python"],
    "tests/cli/test_monitor_stream.py": ["test_monitor_stream"],
    "tests/cli/test_outputs.py": ["test_outputs"],
    "tests/audit/test_static_analysis.py": ["test_static_analysis_gate", "audit_kernel_static_analysis"],
    "spec/model/mode.pml": ["proofs"],
    "spec/model/channel.pml": ["proofs"],
}
done_steps = []


def progress(msg):
    print(f"ssm evidence: {msg}", file=sys.stderr, flush=True)


def run(cmd, cwd=None, env=None, timeout=1800):
    try:
        p = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stdout, p.stderr
    except FileNotFoundError as e:
        return 127, "", str(e)
    except subprocess.TimeoutExpired:
        return 124, "", f"timed out after {timeout} s"


def first_line(cmd):
    rc, out, err = run(cmd, timeout=60)
    text = (out or err).strip().splitlines()
    return text[0].strip() if rc in (0, 1) and text else "not found"


def rel(path):
    """A path as the report shows it: relative to the source tree, or, for a folder outside it,
    its last component marked as such (the report holds no absolute path and no path that
    depends on where the tree or a temporary folder happens to be)."""
    r = os.path.relpath(os.path.abspath(path), ROOT)
    if r == ".." or r.startswith(".." + os.sep):
        return os.path.basename(os.path.normpath(path)) + " (outside the source tree)"
    return r


def ctest_tests(build):
    rc, out, err = run(["ctest", "--test-dir", build, "--show-only=json-v1"], timeout=120)
    if rc != 0:
        return {}
    tests = {}
    for t in json.loads(out).get("tests", []):
        props = {p["name"]: p["value"] for p in t.get("properties", [])}
        tests[t["name"]] = {"command": t.get("command", []), "cwd": props.get("WORKING_DIRECTORY", build),
                            "env": props.get("ENVIRONMENT", [])}
    return tests


def run_tests(build, names, tests, extra_args=None):
    results = {}
    for k, name in enumerate(names):
        t = tests.get(name)
        if not t:
            results[name] = {"verdict": "NOT RUN", "detail": "not in this build"}
            continue
        progress(f"test {k + 1}/{len(names)}: {name}")
        env = dict(os.environ)
        for e in t["env"]:
            key, _, val = e.partition("=")
            env[key] = val
        if name == "test_properties" and "RC_PARAMS" in env:
            env["RC_PARAMS"] = re.sub(r"max_success=\d+", "max_success=100", env["RC_PARAMS"])
        cmd = list(t["command"]) + list((extra_args or {}).get(name, []))
        xml = None
        if cmd and os.path.basename(cmd[0]).startswith("test_") and not cmd[0].endswith(".py") and len(cmd) >= 1:
            xml = tempfile.mktemp(suffix=".xml")
            cmd.append(f"--gtest_output=xml:{xml}")
        rc, out, err = run(cmd, cwd=t["cwd"], env=env)
        r = {"verdict": "PASS" if rc == 0 else "FAIL", "exit": rc}
        if xml and os.path.exists(xml):
            text = open(xml, encoding="utf-8", errors="replace").read()
            m = re.search(r'<testsuites tests="(\d+)" failures="(\d+)" disabled="(\d+)" errors="(\d+)"', text)
            if m:
                r["cases"] = int(m.group(1))
                r["case_failures"] = int(m.group(2)) + int(m.group(4))
            os.remove(xml)
        if rc != 0:
            r["detail"] = (out + err)[-1500:]
        elif name in MEASURING_TESTS:  # their figures (latency, faults injected) go into the report
            r["summary"] = [x for x in out.strip().splitlines() if not x.startswith("FAIL")][-3:]
        results[name] = r
    return results


BUILD_CONDITION = re.compile(r"only in builds (?:configured )?with -D(SSM_[A-Z_]+)=ON")


def cache_options(build):
    """The build's SSM_* options from its CMakeCache.txt (ON/OFF values as booleans)."""
    opts = {}
    path = os.path.join(build, "CMakeCache.txt")
    if os.path.isfile(path):
        for line in open(path, encoding="utf-8", errors="replace"):
            m = re.match(r"(SSM_[A-Z_]+):BOOL=(\S+)", line)
            if m:
                opts[m.group(1)] = m.group(2).upper() in ("ON", "TRUE", "1", "YES")
    return opts


def test_names(path):
    """The ctest entries that run a verifying file: FILE_TESTS, else the file's stem
    (fuzz targets: their corpus replay, STEM_corpus)."""
    names = FILE_TESTS.get(path)
    if names is None:
        stem = os.path.splitext(os.path.basename(path))[0]
        names = [stem + "_corpus"] if path.startswith("fuzz/") else [stem]
    return names


def trace(results, options=None):
    """Requirement rows with a verdict each. A requirement whose statement says it exists
    "only in builds with -DSSM_X=ON" is NOT IN BUILD (outside this build's scope, never a
    pass) when the build has SSM_X off."""
    options = options or {}
    tmp = tempfile.mktemp(suffix=".json")
    rc, out, err = run([sys.executable, os.path.join(ROOT, "tools/trace_check.py"), "--root", ROOT, "--json", tmp])
    rows = json.load(open(tmp))["rows"] if os.path.exists(tmp) else []
    problems = json.load(open(tmp))["problems"] if os.path.exists(tmp) else ["trace checker did not run"]
    if os.path.exists(tmp):
        os.remove(tmp)
    out_rows = []
    for r in rows:
        items = []
        for v in r["verified_by"]:
            names = test_names(v)
            verdicts = [results.get(n, {"verdict": "NOT RUN"})["verdict"] for n in names]
            if "FAIL" in verdicts:
                vv = "FAIL"
            elif "PASS" in verdicts:
                vv = "PASS"
            else:
                vv = "NOT RUN"
            kind = ("fuzz" if v.startswith("fuzz/") else "proof" if v.startswith(("proofs/", "spec/model/"))
                    else "property" if "/property/" in v else "audit" if "/audit/" in v else "test")
            items.append({"file": v, "kind": kind, "tests": names, "verdict": vv})
        vs = [i["verdict"] for i in items]
        cond = BUILD_CONDITION.search(r["statement"])
        if cond and not options.get(cond.group(1), False):
            verdict = "NOT IN BUILD"
        elif not items:
            verdict = "NO VERIFICATION" if r["id"].startswith("REQ-") else "n/a"
        elif "FAIL" in vs:
            verdict = "FAIL"
        elif all(x == "PASS" for x in vs):
            verdict = "PASS"
        elif "PASS" in vs:
            verdict = "PARTIAL"
        else:
            verdict = "NOT RUN"
        out_rows.append({"id": r["id"], "statement": r["statement"], "method": r.get("method", ""),
                         "build_condition": cond.group(1) if cond else None,
                         "implemented_by": r["implemented_by"], "verified_by": items, "verdict": verdict})
    return out_rows, problems, rc


def svg_inline(path):
    text = open(path, encoding="utf-8").read()
    return text[text.find("<svg"):]


def sha256_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def scrub(text, build):
    """Absolute paths of this checkout and of the build, made relative."""
    for base, tag in ((os.path.abspath(build), "<build>"), (ROOT, "<source>")):
        text = text.replace(base + "/", tag + "/").replace(base, tag)
    return text


def build_identity(ssm, build):
    """What was evaluated: the ssm binary and the kernel library by SHA-256,
    and the build type, compilers and kernel flags as the build recorded them
    (build_info.json, compile_commands.json), not as the tools on PATH say."""
    ident = {"ssm": {"file": os.path.basename(ssm), "sha256": sha256_file(ssm)}}
    # The kernel's own account of its version, ABI and ISA (REQ-KER-074).
    ver = subprocess.run([ssm, "--version"], capture_output=True, text=True)
    ident["ssm"]["version"] = ver.stdout.strip() if ver.returncode == 0 else ""
    info_path = os.path.join(build, "build_info.json")
    missing = []
    if os.path.isfile(info_path):
        info = json.load(open(info_path))
        lib = info.pop("kernel_library", "")
        info["cxx_compiler"]["path"] = scrub(info["cxx_compiler"].get("path", ""), build)
        ident["build"] = info
        if lib and os.path.isfile(lib):
            ident["kernel_library"] = {"file": scrub(lib, build), "sha256": sha256_file(lib)}
        else:
            missing.append("the kernel library of BUILD is not built")
    else:
        missing.append("BUILD has no build_info.json (configured by an older ssm-kernel)")
    cc = os.path.join(build, "compile_commands.json")
    cmds = []
    if os.path.isfile(cc):
        for e in json.load(open(cc)):
            if "/ssm_kernel.dir/" in e.get("command", "") or "/ssm_kernel.dir/" in e.get("output", ""):
                cmds.append(scrub(e.get("command", " ".join(e.get("arguments", []))), build))
    if cmds:
        ident["kernel_compile_commands"] = sorted(cmds)
    else:
        missing.append("BUILD records no kernel compile commands (compile_commands.json)")
    ident["incomplete"] = missing
    return ident


def copy_inputs(inputs, dest):
    """Copies every input file into dest, keeping their layout relative to
    their common folder (so the copied configuration still finds its URDF
    and meshes); returns [(role, path in dest, sha256)] and the copied
    configuration's path relative to dest."""
    paths = [os.path.realpath(i["path"]) for i in inputs]
    common = os.path.commonpath([os.path.dirname(p) for p in paths])
    rows, config_rel = [], None
    for i, p in zip(inputs, paths):
        rel_path = os.path.relpath(p, common)
        target = os.path.join(dest, rel_path)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(p, target)
        rows.append({"role": i["role"], "file": "inputs/" + rel_path, "sha256": sha256_file(target)})
        if i["role"] == "config" and config_rel is None:
            config_rel = "inputs/" + rel_path
    return rows, config_rel


def headline(ix):
    """PASS only when everything that the bundle claims ran here and passed:
    every verifying artifact of every requirement in the build ran and passed, every
    ssm verify check passed, the tests ran (not quick mode), coverage, fuzz
    and proofs ran for this source state, and the build is identified.
    Otherwise FAIL (something failed) or INCOMPLETE with what did not run."""
    not_run = []
    if ix["mode"] == "quick":
        not_run.append("quick mode: only the fast tests ran")
    tests = ix.get("tests", {})
    ran = [n for n, r in tests.items() if r["verdict"] != "NOT RUN"]
    if not ran:
        not_run.append("no tests ran: BUILD has no tests (configure with SSM_BUILD_TESTS=ON, e.g. the test preset)")
    elif len(ran) < len(tests):
        not_run.append(f"{len(tests) - len(ran)} of {len(tests)} tests did not run")
    reqs = [r for r in ix.get("trace", {}).get("rows", []) if r["id"].startswith("REQ-")]
    outside = [r for r in reqs if r["verdict"] == "NOT IN BUILD"]
    inscope = [r for r in reqs if r["verdict"] != "NOT IN BUILD"]
    unverified = [r["id"] for r in inscope if r["verdict"] not in ("PASS", "FAIL")]
    if unverified:
        not_run.append(f"{len(unverified)} of {len(inscope)} requirements of this build are not verified by artifacts "
                       "that all ran and passed: " + ", ".join(unverified[:10]) + (" ..." if len(unverified) > 10 else ""))
    scope = [f"{r['id']} is outside this build (-D{r['build_condition']}=OFF)" for r in outside]
    skipped = [c["check"] for c in ix.get("verify", {}).get("checks", []) if c["verdict"] not in ("PASS", "FAIL")]
    if skipped or not ix.get("verify", {}).get("checks"):
        not_run.append("ssm verify checks not run: " + (", ".join(skipped) or "none reported"))
    for key, what in (("coverage", "kernel coverage"), ("fuzz", "fuzz campaigns"), ("proofs", "proofs")):
        v = ix.get(key, {}).get("verdict", "NOT RUN")
        if v != "PASS" and v != "FAIL":
            not_run.append(f"{what}: {ix.get(key, {}).get('detail', 'not run')}")
    if ix.get("identity", {}).get("incomplete"):
        not_run.append("build identity: " + "; ".join(ix["identity"]["incomplete"]))
    failed = sorted(set(ix.get("failed", [])))
    verdict = "FAIL" if failed else ("INCOMPLETE" if not_run else "PASS")
    return {"verdict": verdict, "failed": failed, "not_run": not_run, "scope": scope,
            "counts": {"requirements": len(reqs), "requirements_outside_build": len(outside),
                       "requirements_unverified": len(unverified),
                       "tests": len(tests), "tests_run": len(ran), "failed": len(failed)}}


def results_state(folder):
    """Where results of scripts/test.sh in `folder` belong to the source
    state now: None, or why they cannot be used."""
    stamp = os.path.join(folder, "source_state.json")
    if not os.path.isfile(stamp):
        return f"no source_state.json in {rel(folder)} (results of an unknown source state)"
    here = source_state.state()
    then = json.load(open(stamp))
    if then.get("commit") != here["commit"] or then.get("diff_sha256") != here["diff_sha256"]:
        return f"results in {rel(folder)} belong to another source state (commit {then.get('commit', '?')[:12]})"
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("config")
    ap.add_argument("--out", required=True)
    ap.add_argument("--ssm", required=True)
    ap.add_argument("--build", required=True, help="the build whose tests are run (ctest tree)")
    ap.add_argument("--coverage-build", default=os.path.join(ROOT, "build/coverage"))
    ap.add_argument("--fuzz-build", default=os.path.join(ROOT, "build/fuzz"))
    ap.add_argument("--expect-hash", help="refuse any other configuration (as every ssm command)")
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    if not os.path.isfile(a.config):
        print(f"ssm evidence: {a.config}: no such configuration file", file=sys.stderr)
        return 2
    if not os.path.isdir(a.build):
        print(f"ssm evidence: --build {a.build}: no such build directory", file=sys.stderr)
        return 2
    if not os.path.isfile(os.path.join(a.build, "CMakeCache.txt")):
        print(f"ssm evidence: --build {a.build}: not a CMake build directory (no CMakeCache.txt)", file=sys.stderr)
        return 2
    out = os.path.abspath(a.out)
    work = f"{out}.partial-{os.getpid()}"
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    try:
        return collect(a, out, work)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def collect_inputs(a, ssm, work, index):
    """Copies every input into the bundle; returns (exit code or None, the copy's configuration path)."""
    # 1. Inputs: every file the decision depends on, copied into the bundle;
    # everything below runs on the copy, by a path that does not depend on how
    # the user spelled theirs.
    progress("configuration, inputs, matrices, ISO/TS 15066 audit")
    lock = ["--expect-hash", a.expect_hash] if a.expect_hash else []
    rc, mat, err = run([ssm, "matrix", a.config, "--format", "json"] + lock)
    if rc != 0:
        print(f"ssm evidence: {err.strip()}", file=sys.stderr)
        return (2 if rc == 2 else 1), None
    inputs, config = copy_inputs(json.loads(mat)["inputs"], os.path.join(work, "inputs"))
    rc, mat, err = run([ssm, "matrix", config, "--format", "json"], cwd=work)
    if rc != 0:
        print(f"ssm evidence: the bundle's copy of the inputs does not load: {err.strip()}", file=sys.stderr)
        return 1, None
    matrices = json.loads(mat)
    matrices.pop("inputs", None)
    index["config"] = {"file": config, "sha256": matrices["config_hash"], "file_sha256": sha256_file(os.path.join(work, config))}
    index["inputs"] = inputs
    index["matrices"] = matrices
    rc, iso, err = run([ssm, "iso", config], cwd=work)
    index["iso15066"] = {"exit": rc, "audit": iso.strip().splitlines()}
    return None, config


def collect_verify(a, ssm, config, work, index, failed):
    progress("ssm verify (kernel vs reference, fail-safe, FK, ISO, compensation coverage)")
    rc, vout, verr = run([ssm, "verify", config, "--cases", "500" if a.quick else "5000", "--seed", "1",
                          "--junit", "verify.xml"], cwd=work)
    checks = []
    for line in vout.splitlines():
        m = re.match(r"^(\S+)\s+(PASS|FAIL|SKIP)\s+cases (\d+)\s+seed (\d+)\s*(.*)$", line)
        if m:
            checks.append({"check": m.group(1), "verdict": m.group(2), "cases": int(m.group(3)),
                           "seed": int(m.group(4)), "message": m.group(5).strip()})
        elif line.startswith("  counterexample: ") and checks:
            checks[-1]["counterexample"] = line[len("  counterexample: "):]
    index["verify"] = {"exit": rc, "checks": checks}
    failed += [f"verify: {c['check']}" for c in checks if c["verdict"] == "FAIL"]
    if rc != 0 and not checks:
        failed.append("verify: did not run (" + verr.strip()[-200:] + ")")



def collect_tests(a, build, work, index, failed):
    """Runs the build's tests (all, or the quick set); returns their results and the proofs' JSON path."""
    # Tests, properties, fuzz corpora, proofs, audits.
    tests = ctest_tests(build)
    names = sorted(tests) if not a.quick else [n for n in QUICK_TESTS if n in tests]
    proofs_json = os.path.join(work, ".proofs_run.json")
    results = run_tests(build, names, tests, {"proofs": ["--json", proofs_json]})
    for n in sorted(tests):
        results.setdefault(n, {"verdict": "NOT RUN", "detail": "quick mode"})
    index["tests"] = results
    failed += [f"test: {n}" for n, r in results.items() if r["verdict"] == "FAIL"]

    return results, proofs_json


def collect_trace(a, results, index, failed):
    # Requirements trace with verdicts.
    progress("requirements trace")
    rows, problems, trc = trace(results, cache_options(a.build))
    index["trace"] = {"rows": rows, "problems": problems}
    failed += [f"requirement: {r['id']}" for r in rows if r["verdict"] == "FAIL"]
    failed += [f"trace: {p}" for p in problems]

    return rows


def collect_coverage(a, index, failed):
    # Coverage of kernel/ (from the coverage build of scripts/test.sh, for this source state).
    cov = os.path.join(a.coverage_build, "kernel_coverage.json")
    stale = results_state(a.coverage_build)
    if os.path.exists(cov) and stale is None:
        c = json.load(open(cov))
        index["coverage"] = {"source": "gcovr summary of " + rel(a.coverage_build),
                             "lines": [c.get("line_covered"), c.get("line_total"), c.get("line_percent")],
                             "branches": [c.get("branch_covered"), c.get("branch_total"), c.get("branch_percent")],
                             "verdict": "PASS" if c.get("line_percent") == 100.0 and c.get("branch_percent") == 100.0 else "FAIL"}
    else:
        index["coverage"] = {"verdict": "NOT RUN", "detail": stale if os.path.exists(cov) else
                             f"no coverage results in {rel(a.coverage_build)} (scripts/test.sh makes build/coverage)"}
    if index["coverage"]["verdict"] == "FAIL":
        failed.append("coverage below 100 %")



def collect_fuzz(a, index, failed):
    # Fuzzing campaigns (logs of scripts/test.sh, for this source state).
    fdir = a.fuzz_build
    logs = sorted(f[:-4] for f in (os.listdir(fdir) if os.path.isdir(fdir) else []) if f.startswith("fuzz_") and f.endswith(".log"))
    stale = results_state(fdir)
    if logs and stale is None:
        targets = {}
        for name in logs:
            text = open(os.path.join(fdir, name + ".log"), errors="replace").read()
            units = re.findall(r"stat::number_of_executed_units:\s*(\d+)", text)
            targets[name] = {"executed_units": int(units[-1]) if units else None,
                             "verdict": "PASS" if "Done " in text and "ERROR" not in text else "FAIL"}
        bad = [n for n, t in targets.items() if t["verdict"] == "FAIL"]
        index["fuzz"] = {"verdict": "FAIL" if bad else "PASS", "targets": targets}
        failed += [f"fuzz: {n}" for n in bad]
    else:
        index["fuzz"] = {"verdict": "NOT RUN", "detail": stale if logs else
                         f"no fuzz logs in {rel(fdir)} (scripts/test.sh fuzzes each target)"}



def collect_static(build, results, work, index, failed):
    # Static analysis: kernel gated on dispositions, adapters counted.
    progress("static analysis (cppcheck, clang-tidy)")
    sa_json = os.path.join(work, ".static.json")
    rc, so, se = run([sys.executable, os.path.join(ROOT, "tools/static_analysis.py"), "--build", build, "--adapters",
                      "--json", sa_json], timeout=1800)
    if os.path.exists(sa_json):
        sa = json.load(open(sa_json))
        os.remove(sa_json)
        sa["verdict"] = "PASS" if rc == 0 else "FAIL"
    else:
        sa = {"verdict": "NOT RUN", "detail": (so + se).strip()[-400:]}
    if sa["verdict"] == "FAIL":
        failed.append("static analysis: undispositioned kernel finding")
    flags = re.findall(r"-W[\w=-]+|-f[\w-]+", open(os.path.join(ROOT, "kernel/CMakeLists.txt")).read())
    sa["strict_warnings"] = {"flags": sorted(set(flags)),
                             "verdict": results.get("audit_kernel_flags", {}).get("verdict", "NOT RUN"),
                             "detail": "the kernel builds with these and -Werror; audit_kernel_flags checks them"}
    index["static_analysis"] = sa



def collect_audits(build, results, index):
    # Allocation-free and stack usage.
    stack = os.path.join(build, "stack_usage.txt")
    index["kernel_audits"] = {
        "allocation_free_symbols": results.get("audit_kernel_symbols", {}).get("verdict", "NOT RUN"),
        "allocation_trap": results.get("test_alloc_trap", {}).get("verdict", "NOT RUN"),
        "stack_usage": results.get("audit_kernel_stack", {}).get("verdict", "NOT RUN"),
        "stack_report": open(stack).read().splitlines() if os.path.exists(stack) and
        results.get("audit_kernel_stack", {}).get("verdict") == "PASS" else [],
    }



def collect_tools(index):
    # Source state and the tools (versions at report time, labelled so;
    # the compilers that built the kernel are in identity).
    index["source"] = source_state.state()
    index["tools_at_report_time"] = {k: first_line(v) for k, v in {
        "cmake": ["cmake", "--version"], "gcovr": ["gcovr", "--version"], "coqc": ["coqc", "--version"],
        "gappa": ["gappa", "--version"], "spin": ["spin", "-V"], "python3": [sys.executable, "--version"],
        "chromium": ["chromium", "--version"]}.items()}



def collect_proofs(results, proofs_json, index):
    # Proofs: this bundle's run, and the committed counts apart.
    committed = json.load(open(os.path.join(ROOT, "proofs/results.json")))
    if os.path.exists(proofs_json):
        pr = json.load(open(proofs_json))
        os.remove(proofs_json)
        index["proofs"] = {"verdict": results["proofs"]["verdict"], "this_run": pr["results"],
                           "problems": pr["problems"], "committed_counts": committed}
    else:
        why = results.get("proofs", {}).get("detail", "the proofs test is not in this build")
        index["proofs"] = {"verdict": "NOT RUN", "detail": why, "committed_counts": committed}
    arch = kernel_arch(index.get("identity", {}).get("ssm", {}).get("version", ""))
    index["mutation"] = mutation_result(os.path.join(ROOT, MUTATION_RECORDS[arch]), ROOT, arch)
    index["online_latency"] = latency_result(os.path.join(ROOT, "tools/online/latency.json"), ROOT)


def committed_result(path, now, ran, tool, none):
    """A committed run's record (path), marked STALE (its own verdict kept as verdict_of_run)
    when the SHA-256 of the sources it ran is not `now`, this tree's; NOT RUN without one."""
    if not os.path.exists(path):
        return {"verdict": "NOT RUN", "detail": none}
    rec = json.load(open(path))
    if rec.get("files_sha256") != now:
        rec["verdict_of_run"] = rec.get("verdict")
        rec["verdict"] = "STALE"
        rec["detail"] = (f"the run {ran} than this tree's (SHA-256 {rec.get('files_sha256') or 'not recorded'}, "
                         f"this tree {now}): rerun {tool}")
    return rec


# The committed mutation record of each kernel ISA (REQ-KER-074): mutate.py
# --kernel-arch builds its copies for that ISA, and only then compiles and
# mutates for real the code of that ISA (the AVX branches for x86-64-v3).
MUTATION_RECORDS = {"": "tools/mutation/results.json", "x86-64-v3": "tools/mutation/results-v3.json"}


def kernel_arch(version):
    """The kernel ISA of `ssm --version` ("... (kernel ABI 6, x86-64-v3, 4 lanes)"): "" for the baseline."""
    return "x86-64-v3" if ", x86-64-v3, " in version else ""


def mutation_result(path, root, arch=""):
    """The committed mutation run: a score says nothing about kernel code it never saw,
    nor about the kernel built for another ISA than the run built (`arch`, "" the baseline)."""
    sys.path.insert(0, os.path.join(ROOT, "tools/mutation"))
    import mutate  # noqa: E402
    tool = "tools/mutation/mutate.py" + (f" --kernel-arch {arch}" if arch else "")
    rec = committed_result(path, mutate.sources_sha256(root), "mutated other kernel sources", tool, "no mutation run")
    if rec["verdict"] != "NOT RUN":
        built = [f for f in rec.get("build", []) if f.startswith("-DSSM_KERNEL_ARCH=")]
        if built != [f"-DSSM_KERNEL_ARCH={arch}"]:
            ran = (built[0].split("=", 1)[1] or "the baseline") if len(built) == 1 else "an unrecorded ISA"
            why = f"the run built the kernel for {ran}, this bundle's kernel is built for {arch or 'the baseline'}"
            rec.setdefault("verdict_of_run", rec.get("verdict"))
            rec["verdict"] = "STALE"
            rec["detail"] = f"{why}; {rec['detail']}" if "detail" in rec else f"{why}: rerun {tool}"
    rec["bundle_kernel_arch"] = arch or "baseline"  # the ISA this record was checked against
    return rec


def latency_result(path, root):
    """The committed end-to-end latency measurement, of the pipeline's sources it ran."""
    sys.path.insert(0, os.path.join(ROOT, "tools/online"))
    import measure_latency  # noqa: E402
    rec = committed_result(path, measure_latency.sources_sha256(root), "measured other sources of the pipeline",
                           "tools/online/measure_latency.py",
                           "no latency measurement (tools/online/measure_latency.py)")
    if rec["verdict"] not in ("STALE", "NOT RUN") and rec.get("ssm_built_by_tool") is not True:
        rec["verdict_of_run"] = rec.get("verdict")
        rec["verdict"] = "STALE"
        rec["detail"] = ("the run measured a binary the tool did not build from these sources (--ssm, or a record "
                         "that does not say): rerun tools/online/measure_latency.py without --ssm")
    return rec


def collect_scenario(a, ssm, config, work, index, failed):
    """The cell on a simulated approach (the Nao's wrist approach, or for a URDF
    cell its own arm at the workbench, REQ-SIM-011); returns the replay folder."""
    progress("scenario replay for the plots")
    fps = "5" if a.quick else "15"
    try:
        urdf = "urdf" in json.load(open(config)).get("robot", {})
    except (OSError, ValueError, AttributeError):
        urdf = False  # ssm simulate and ssm replay report what is wrong with it
    script = "workbench" if urdf else "wrist"
    cmd = [ssm, "simulate", "--script", script, "--seed", "1", "--fps", fps, "--out", ".session"]
    if urdf:
        cmd += ["--cell", os.path.abspath(config)]
    rc1, _, e1 = run(cmd, cwd=work)
    rc2, rout, e2 = run([ssm, "replay", ".session", "--config", config, "--out", "replay"], cwd=work) if rc1 == 0 else (1, "", e1)
    shutil.rmtree(os.path.join(work, ".session"), ignore_errors=True)
    rep = os.path.join(work, "replay")
    if os.path.exists(os.path.join(rep, "summary.json")):
        s = json.load(open(os.path.join(rep, "summary.json")))
        index["scenario"] = {"script": script, "fps": int(fps), "seed": 1, "exit": rc2, "plots": s.get("plots", []),
                             "summary": {k: s[k] for k in ("frames", "time_in_mode_s", "first_reduced_t", "first_stop_t",
                                                           "resumed_t", "worst_margin", "faults", "ground_truth") if k in s}}
    else:
        index["scenario"] = {"verdict": "FAIL", "detail": (e1 + e2)[-800:]}
        failed.append("scenario replay")
    if rc2 != 0:
        failed.append("scenario replay: ground truth" if rc2 == 1 else "scenario replay")

    return rep


def finish(out, work, index, rep, build, rows, results):
    """Writes index.json, its digest, run.json and report.html, replaces the previous bundle whole, prints the headline."""
    index["headline"] = headline(index)
    blob = scrub(json.dumps(index, indent=1, sort_keys=True, ensure_ascii=False) + "\n", build)
    digest = hashlib.sha256(blob.encode()).hexdigest()
    open(os.path.join(work, "index.json"), "w", encoding="utf-8").write(blob)
    open(os.path.join(work, "index.json.sha256"), "w").write(digest + "  index.json\n")
    # Outside the hashed part: when this bundle was made.
    open(os.path.join(work, "run.json"), "w").write(json.dumps(
        {"generated_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
         "index_sha256": digest}) + "\n")
    write_html(work, json.loads(blob), rep)
    # Replace the previous bundle only now, whole.
    old = f"{out}.old-{os.getpid()}"
    if os.path.exists(out):
        os.rename(out, old)
    os.rename(work, out)
    shutil.rmtree(old, ignore_errors=True)
    hl = index["headline"]
    print(f"evidence: {out}/report.html, {out}/index.json (sha256 {digest[:16]}...)")
    n_req = sum(1 for r in rows if r["id"].startswith("REQ-"))
    print(f"  requirements: {n_req}, " + ", ".join(f"{v} {sum(1 for r in rows if r['id'].startswith('REQ-') and r['verdict'] == v)}"
                                                 for v in ("PASS", "PARTIAL", "NOT RUN", "FAIL", "NO VERIFICATION",
                                                           "NOT IN BUILD")))
    print(f"  tests run: {hl['counts']['tests_run']} of {hl['counts']['tests']}, failed: "
          f"{sum(1 for r in results.values() if r['verdict'] == 'FAIL')}; coverage: {index['coverage']['verdict']}; "
          f"fuzz: {index['fuzz']['verdict']}; proofs: {index['proofs']['verdict']}")
    print(f"{hl['verdict']}")
    for f in hl["failed"]:
        print(f"  failed: {f}")
    for n in hl["not_run"]:
        print(f"  not run: {n}")
    for n in hl.get("scope", []):
        print(f"  scope: {n}")
    return {"PASS": 0, "FAIL": 1, "INCOMPLETE": 3}[hl["verdict"]]




def collect(a, out, work):
    index = {"format": "ssm-evidence/2", "mode": "quick" if a.quick else "full"}
    failed = []
    ssm = os.path.abspath(a.ssm)
    build = os.path.abspath(a.build)
    # 1. Inputs: every file the decision depends on, copied into the bundle;
    # everything below runs on the copy, by a path that does not depend on how
    # the user spelled theirs.
    rc, config = collect_inputs(a, ssm, work, index)
    if rc is not None:
        return rc
    collect_verify(a, ssm, config, work, index, failed)
    # 2. Build identity.
    index["identity"] = build_identity(ssm, build)
    # 3. Tests, properties, fuzz corpora, proofs, audits; 4. the requirements trace.
    results, proofs_json = collect_tests(a, build, work, index, failed)
    rows = collect_trace(a, results, index, failed)
    # 5. Coverage; 6. fuzzing (both from scripts/test.sh's builds, for this source state).
    collect_coverage(a, index, failed)
    collect_fuzz(a, index, failed)
    # 7. Static analysis; 8. allocation-free and stack usage; 9. source state and tools.
    collect_static(build, results, work, index, failed)
    collect_audits(build, results, index)
    collect_tools(index)
    # 10. Proofs; 11. the scenario plots.
    collect_proofs(results, proofs_json, index)
    rep = collect_scenario(a, ssm, config, work, index, failed)
    index["failed"] = sorted(set(failed))
    return finish(out, work, index, rep, build, rows, results)


def write_html(work, ix, rep):
    """report.html from tools/templates/evidence.html.j2 (jinja2, autoescaped): the index's
    values, the bundle's SVG plots inline and the overlay image embedded."""
    import jinja2
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(os.path.join(os.path.dirname(os.path.abspath(__file__)), "templates")),
                             autoescape=True, undefined=jinja2.StrictUndefined, keep_trailing_newline=True)
    env.filters["tojson_sorted"] = lambda v, indent=None: json.dumps(v, indent=indent, sort_keys=True)
    ran = sorted((n, r) for n, r in ix["tests"].items() if r["verdict"] != "NOT RUN")
    notrun = sorted(n for n, r in ix["tests"].items() if r["verdict"] == "NOT RUN")
    sc = ix.get("scenario", {})
    plots = [(p, svg_inline(os.path.join(rep, p))) for p in sc.get("plots", []) if os.path.exists(os.path.join(rep, p))]
    ov = os.path.join(rep, "overlay.png")
    overlay = base64.b64encode(open(ov, "rb").read()).decode() if os.path.exists(ov) else None
    text = env.get_template("evidence.html.j2").render(
        ix=ix, ran=ran, notrun=notrun, plots=plots, overlay=overlay,
        scenario_summary=json.dumps(sc.get("summary", sc), indent=1, sort_keys=True)[:4000])
    open(os.path.join(work, "report.html"), "w", encoding="utf-8").write(text)


if __name__ == "__main__":
    sys.exit(main())
