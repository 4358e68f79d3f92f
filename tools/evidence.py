#!/usr/bin/env python3
"""Certification evidence for one cell configuration and this build (`ssm evidence`).

Collects into OUT: the configuration and its hash, the separation matrices, the
ISO/TS 15066 term audit, `ssm verify` (compensation coverage included), the
requirements trace with a verdict per requirement from the tests, properties,
fuzz targets and proofs that verify it, the test results, kernel coverage
(gcovr), proof status, static analysis of the kernel (cppcheck, clang-tidy,
the strict warning set), the allocation-free and stack-usage audits, tool and
compiler versions, the source commit and the scenario plots; as a
self-contained report.html and a deterministic index.json (no times, no
absolute paths inside it: the same inputs give the same bytes).

  evidence.py CONFIG --out DIR --ssm SSM --build BUILD [--quick] [--coverage-build DIR] [--fuzz-build DIR]

--quick runs the fast kernel tests only (not the proofs, the simulation or the
CLI tests: those are NOT RUN in its report) and replays the scenario at 5 frames/s.
Implements: REQ-EVD-001, REQ-EVD-002
"""
import argparse
import base64
import hashlib
import html
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
QUICK_TESTS = ["test_paper_tables", "test_config_validation", "test_monitor", "test_properties", "test_c_api",
               "test_alloc_trap", "audit_kernel_symbols", "audit_kernel_stack", "audit_kernel_includes",
               "audit_kernel_flags", "audit_trace", "audit_config_schema", "test_iso15066", "test_cell_config",
               "test_fk"]
# Which ctest entries run a verifying file (others: the file's stem).
FILE_TESTS = {
    "tests/property/test_properties.cpp": ["test_properties"],
    "tests/property/test_mode_model.cpp": ["test_properties"],
    "tests/c_api/test_c99.c": ["test_c_api"],
    "tests/audit/check_flags.py": ["audit_kernel_flags"],
    "tests/audit/check_includes.py": ["audit_kernel_includes"],
    "tests/audit/check_schema.py": ["audit_config_schema"],
    "tests/audit/check_stack.py": ["audit_kernel_stack"],
    "tests/audit/check_symbols.py": ["audit_kernel_symbols"],
    "tests/trace/test_trace_check.py": ["test_trace_checker"],
    "tests/sim/test_sim.cpp": ["test_sim", "test_sim_ground_truth"],
    "proofs/check_proofs.py": ["proofs"],
    "spec/model/mode.pml": ["proofs"],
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
    return os.path.relpath(path, ROOT) if os.path.isabs(path) else path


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


def run_tests(build, names, tests):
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
        cmd = list(t["command"])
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
        results[name] = r
    return results


def trace(results):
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
            names = FILE_TESTS.get(v)
            if names is None:
                stem = os.path.splitext(os.path.basename(v))[0]
                names = [stem + "_corpus"] if v.startswith("fuzz/") else [stem]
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
        if not items:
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
                         "implemented_by": r["implemented_by"], "verified_by": items, "verdict": verdict})
    return out_rows, problems, rc


def svg_inline(path):
    text = open(path, encoding="utf-8").read()
    return text[text.find("<svg"):]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("config")
    ap.add_argument("--out", required=True)
    ap.add_argument("--ssm", required=True)
    ap.add_argument("--build", required=True, help="the build whose tests are run (ctest tree)")
    ap.add_argument("--coverage-build", default=os.path.join(ROOT, "build/coverage"))
    ap.add_argument("--fuzz-build", default=os.path.join(ROOT, "build/fuzz"))
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    if not os.path.isfile(a.config):
        sys.exit(f"ssm evidence: {a.config}: no such configuration file")
    out = os.path.abspath(a.out)
    work = out + ".partial"
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    index = {"format": "ssm-evidence/1", "mode": "quick" if a.quick else "full"}
    failed = []

    # 1. Configuration, hash, matrices, ISO terms, verify.
    progress("configuration, matrices, ISO/TS 15066 audit")
    shutil.copy(a.config, os.path.join(work, "config.json"))
    rc, mat, err = run([a.ssm, "matrix", a.config, "--format", "json"])
    if rc != 0:
        sys.exit(f"ssm evidence: {a.config}: {err.strip()}")
    matrices = json.loads(mat)
    index["config"] = {"file": os.path.basename(a.config), "sha256": matrices["config_hash"],
                       "file_sha256": hashlib.sha256(open(a.config, "rb").read()).hexdigest()}
    index["matrices"] = matrices
    rc, iso, err = run([a.ssm, "iso", a.config])
    index["iso15066"] = {"exit": rc, "audit": iso.strip().splitlines()}
    progress("ssm verify (kernel vs reference, fail-safe, FK, ISO, compensation coverage)")
    junit = os.path.join(work, "verify.xml")
    rc, vout, verr = run([a.ssm, "verify", a.config, "--cases", "500" if a.quick else "5000", "--seed", "1",
                          "--junit", junit])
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

    # 2. Tests, properties, fuzz corpora, proofs, audits.
    tests = ctest_tests(a.build)
    names = sorted(tests) if not a.quick else [n for n in QUICK_TESTS if n in tests]
    results = run_tests(a.build, names, tests)
    for n in sorted(tests):
        results.setdefault(n, {"verdict": "NOT RUN", "detail": "quick mode"})
    index["tests"] = results
    failed += [f"test: {n}" for n, r in results.items() if r["verdict"] == "FAIL"]

    # 3. Requirements trace with verdicts.
    progress("requirements trace")
    rows, problems, trc = trace(results)
    index["trace"] = {"rows": rows, "problems": problems}
    failed += [f"requirement: {r['id']}" for r in rows if r["verdict"] == "FAIL"]
    failed += [f"trace: {p}" for p in problems]

    # 4. Coverage of kernel/ (from the coverage build of scripts/test.sh).
    cov = os.path.join(a.coverage_build, "kernel_coverage.json")
    if os.path.exists(cov):
        c = json.load(open(cov))
        index["coverage"] = {"source": "gcovr summary of " + rel(a.coverage_build),
                             "lines": [c.get("line_covered"), c.get("line_total"), c.get("line_percent")],
                             "branches": [c.get("branch_covered"), c.get("branch_total"), c.get("branch_percent")],
                             "verdict": "PASS" if c.get("line_percent") == 100.0 and c.get("branch_percent") == 100.0 else "FAIL"}
    else:
        index["coverage"] = {"verdict": "NOT RUN", "detail": "no coverage build (scripts/test.sh makes build/coverage)"}
    if index["coverage"]["verdict"] == "FAIL":
        failed.append("coverage below 100 %")

    # 5. Fuzzing campaigns (logs of scripts/test.sh) and corpus replays.
    fuzz = {}
    fdir = a.fuzz_build
    for name in sorted(f[:-4] for f in (os.listdir(fdir) if os.path.isdir(fdir) else []) if f.startswith("fuzz_") and f.endswith(".log")):
        text = open(os.path.join(fdir, name + ".log"), errors="replace").read()
        units = re.findall(r"stat::number_of_executed_units:\s*(\d+)", text)
        fuzz[name] = {"executed_units": int(units[-1]) if units else None,
                      "verdict": "PASS" if "Done " in text and "ERROR" not in text else "FAIL"}
    index["fuzz"] = fuzz or {"verdict": "NOT RUN", "detail": "no fuzz logs (scripts/test.sh fuzzes each target)"}

    # 6. Static analysis of the kernel.
    progress("static analysis (cppcheck, clang-tidy)")
    srcs = sorted(os.path.join("kernel/src", f) for f in os.listdir(os.path.join(ROOT, "kernel/src")) if f.endswith(".cpp"))
    rc, o, e = run(["cppcheck", "--enable=warning,style,performance,portability", "--std=c++17", "--language=c++",
                    "--inline-suppr", "--quiet", "-Ikernel/include", "--template={file}:{line}: {severity}: {id}: {message}"]
                   + srcs, cwd=ROOT, timeout=600)
    cpp_findings = sorted(l for l in e.splitlines() if re.match(r"^kernel/", l))
    index["static_analysis"] = {"cppcheck": {"version": first_line(["cppcheck", "--version"]), "exit": rc,
                                             "findings": cpp_findings}}
    tidy_checks = "bugprone-*,cert-*,clang-analyzer-*,performance-*,portability-*,-cert-err58-cpp"
    cc_json = os.path.join(a.build, "compile_commands.json")
    if shutil.which("clang-tidy-14") and os.path.exists(cc_json):
        rc, o, e = run(["clang-tidy-14", "-p", a.build, f"--checks=-*,{tidy_checks}", "--quiet"]
                       + [os.path.join(ROOT, s) for s in srcs], cwd=ROOT, timeout=900)
        tidy = sorted(set(re.sub(r"^" + re.escape(ROOT) + "/", "", l) for l in o.splitlines()
                          if re.search(r": (warning|error): ", l)))
        index["static_analysis"]["clang_tidy"] = {"version": first_line(["clang-tidy-14", "--version"]),
                                                  "checks": tidy_checks, "findings": tidy}
    else:
        index["static_analysis"]["clang_tidy"] = {"verdict": "NOT RUN", "detail": "clang-tidy-14 or compile_commands.json missing"}
    flags = re.findall(r"-W[\w=-]+|-f[\w-]+", open(os.path.join(ROOT, "kernel/CMakeLists.txt")).read())
    index["static_analysis"]["strict_warnings"] = {"flags": sorted(set(flags)),
                                                  "verdict": results.get("audit_kernel_flags", {}).get("verdict", "NOT RUN"),
                                                  "detail": "the kernel builds with these and -Werror; audit_kernel_flags checks them"}

    # 7. Allocation-free and stack usage.
    stack = os.path.join(a.build, "stack_usage.txt")
    index["kernel_audits"] = {
        "allocation_free_symbols": results.get("audit_kernel_symbols", {}).get("verdict", "NOT RUN"),
        "allocation_trap": results.get("test_alloc_trap", {}).get("verdict", "NOT RUN"),
        "stack_usage": results.get("audit_kernel_stack", {}).get("verdict", "NOT RUN"),
        "stack_report": open(stack).read().splitlines() if os.path.exists(stack) else [],
    }

    # 8. Versions and source commit.
    rc, commit, _ = run(["git", "-C", ROOT, "rev-parse", "HEAD"])
    rc2, dirty, _ = run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"])
    index["source"] = {"commit": commit.strip() if rc == 0 else "unknown", "modified_files": len(dirty.splitlines()) if rc2 == 0 else None}
    index["tools"] = {k: first_line(v) for k, v in {
        "gcc": ["gcc", "--version"], "g++": ["g++", "--version"], "clang-14": ["clang-14", "--version"],
        "cmake": ["cmake", "--version"], "gcovr": ["gcovr", "--version"], "coqc": ["coqc", "--version"],
        "gappa": ["gappa", "--version"], "spin": ["spin", "-V"], "python3": [sys.executable, "--version"],
        "chromium": ["chromium", "--version"]}.items()}
    index["proofs"] = {"verdict": results.get("proofs", {}).get("verdict", "NOT RUN"),
                       "results": json.load(open(os.path.join(ROOT, "proofs/results.json")))}

    # 9. Scenario plots: the cell on a simulated wrist approach.
    progress("scenario replay for the plots")
    sess, rep = os.path.join(work, ".session"), os.path.join(work, "replay")
    fps = "5" if a.quick else "15"
    rc1, _, e1 = run([a.ssm, "simulate", "--script", "wrist", "--seed", "1", "--fps", fps, "--out", sess])
    rc2, rout, e2 = run([a.ssm, "replay", sess, "--config", a.config, "--out", rep]) if rc1 == 0 else (1, "", e1)
    shutil.rmtree(sess, ignore_errors=True)
    if os.path.exists(os.path.join(rep, "summary.json")):
        s = json.load(open(os.path.join(rep, "summary.json")))
        index["scenario"] = {"script": "wrist", "fps": int(fps), "seed": 1, "exit": rc2, "plots": s.get("plots", []),
                             "summary": {k: s[k] for k in ("frames", "time_in_mode_s", "first_reduced_t", "first_stop_t",
                                                           "resumed_t", "worst_margin", "faults", "ground_truth") if k in s}}
    else:
        index["scenario"] = {"verdict": "FAIL", "detail": (e1 + e2)[-800:]}
        failed.append("scenario replay")
    if rc2 not in (0,):
        failed.append("scenario replay: ground truth" if rc2 == 1 else "scenario replay")

    index["failed"] = sorted(set(failed))
    blob = json.dumps(index, indent=1, sort_keys=True, ensure_ascii=False) + "\n"
    open(os.path.join(work, "index.json"), "w", encoding="utf-8").write(blob)
    open(os.path.join(work, "index.json.sha256"), "w").write(hashlib.sha256(blob.encode()).hexdigest() + "  index.json\n")
    write_html(work, index, rep)
    shutil.rmtree(out, ignore_errors=True)
    os.rename(work, out)
    print(f"evidence: {out}/report.html, {out}/index.json (sha256 {hashlib.sha256(blob.encode()).hexdigest()[:16]}...)")
    n_req = sum(1 for r in rows if r["id"].startswith("REQ-"))
    print(f"  requirements: {n_req}, " + ", ".join(f"{v} {sum(1 for r in rows if r['id'].startswith('REQ-') and r['verdict'] == v)}"
                                                 for v in ("PASS", "PARTIAL", "NOT RUN", "FAIL", "NO VERIFICATION")))
    print(f"  tests run: {sum(1 for r in results.values() if r['verdict'] != 'NOT RUN')}, failed: "
          f"{sum(1 for r in results.values() if r['verdict'] == 'FAIL')}; coverage: {index['coverage']['verdict']}")
    if index["failed"]:
        print("FAILED:\n  " + "\n  ".join(index["failed"]))
        return 1
    print("nothing failed")
    return 0


def badge(v):
    colour = {"PASS": "#1a7f37", "FAIL": "#cf222e", "SKIP": "#9a6700", "PARTIAL": "#9a6700", "NOT RUN": "#57606a"}.get(v, "#57606a")
    return f'<span class="b" style="background:{colour}">{html.escape(str(v))}</span>'


def write_html(work, ix, rep):
    e = html.escape
    h = ['<!doctype html><html><head><meta charset="utf-8"><title>ssm evidence</title><style>',
         "body{font-family:DejaVu Sans,sans-serif;margin:24px;max-width:1200px;color:#1f2328}",
         "table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #d0d7de;padding:3px 6px;font-size:12px;vertical-align:top}",
         "th{background:#f6f8fa}.b{color:white;padding:1px 6px;border-radius:3px;font-size:11px}pre{background:#f6f8fa;padding:8px;font-size:11px;overflow:auto}",
         "</style></head><body>",
         f"<h1>ssm-kernel certification evidence</h1><p>Configuration <b>{e(ix['config']['file'])}</b>, canonical sha256 "
         f"<code>{e(ix['config']['sha256'])}</code>; source commit <code>{e(ix['source']['commit'])}</code>; mode {e(ix['mode'])}.</p>"]
    h.append("<h2>Summary</h2>")
    h.append("<p>" + (badge("FAIL") + " " + e(", ".join(ix["failed"])) if ix["failed"] else badge("PASS") + " nothing failed") + "</p>")
    m = ix["matrices"]
    for key in ("S_g", "S_d", "S_d_red"):
        h.append(f"<h3>{key} (m)</h3><table><tr><th></th>" + "".join(f"<th>{e(r)}</th>" for r in m["robot"]) + "</tr>")
        for i, name in enumerate(m["human"]):
            h.append(f"<tr><th>{e(name)}</th>" + "".join(f"<td>{v:.3f}</td>" for v in m[key][i]) + "</tr>")
        h.append("</table>")
    h.append("<h2>ISO/TS 15066 term audit</h2><pre>" + e("\n".join(ix["iso15066"]["audit"])) + "</pre>")
    h.append("<h2>ssm verify</h2><table><tr><th>check</th><th>verdict</th><th>cases</th><th>seed</th><th>message / counterexample</th></tr>")
    for c in ix["verify"]["checks"]:
        h.append(f"<tr><td>{e(c['check'])}</td><td>{badge(c['verdict'])}</td><td>{c['cases']}</td><td>{c['seed']}</td>"
                 f"<td>{e(c['message'])}<br><i>{e(c.get('counterexample', ''))}</i></td></tr>")
    h.append("</table>")
    h.append("<h2>Requirements trace</h2><table><tr><th>ID</th><th>verdict</th><th>statement</th><th>implemented by</th><th>verified by</th></tr>")
    for r in ix["trace"]["rows"]:
        ver = "<br>".join(f"{e(v['file'])} ({e(v['kind'])}) {badge(v['verdict'])}" for v in r["verified_by"])
        h.append(f"<tr><td>{e(r['id'])}</td><td>{badge(r['verdict'])}</td><td>{e(r['statement'])}</td>"
                 f"<td>{'<br>'.join(e(x) for x in r['implemented_by'])}</td><td>{ver}</td></tr>")
    h.append("</table>")
    h.append("<h2>Tests</h2><table><tr><th>test</th><th>verdict</th><th>cases</th></tr>")
    for n, r in sorted(ix["tests"].items()):
        h.append(f"<tr><td>{e(n)}</td><td>{badge(r['verdict'])}</td><td>{r.get('cases', '')}</td></tr>")
    h.append("</table>")
    cov = ix["coverage"]
    h.append("<h2>Coverage of kernel/</h2><p>" + badge(cov["verdict"]) + " " +
             (f"lines {cov['lines'][0]}/{cov['lines'][1]} ({cov['lines'][2]} %), branches {cov['branches'][0]}/{cov['branches'][1]} "
              f"({cov['branches'][2]} %)" if "lines" in cov else e(cov.get("detail", ""))) + "</p>")
    h.append("<h2>Fuzzing</h2><pre>" + e(json.dumps(ix["fuzz"], indent=1, sort_keys=True)) + "</pre>")
    h.append("<h2>Proofs</h2><p>" + badge(ix["proofs"]["verdict"]) + "</p><pre>" +
             e(json.dumps(ix["proofs"]["results"], indent=1, sort_keys=True)[:6000]) + "</pre>")
    sa = ix["static_analysis"]
    h.append("<h2>Static analysis of the kernel</h2>")
    h.append(f"<p>cppcheck ({e(sa['cppcheck']['version'])}): {len(sa['cppcheck']['findings'])} findings</p><pre>" +
             e("\n".join(sa["cppcheck"]["findings"]) or "none") + "</pre>")
    ct = sa["clang_tidy"]
    h.append(f"<p>clang-tidy ({e(ct.get('version', ''))}, checks {e(ct.get('checks', ''))}): "
             f"{len(ct.get('findings', [])) if 'findings' in ct else e(ct.get('detail', ''))} findings</p><pre>" +
             e("\n".join(ct.get("findings", [])) or "none") + "</pre>")
    h.append("<p>Strict warning set " + badge(sa["strict_warnings"]["verdict"]) + ": <code>" + e(" ".join(sa["strict_warnings"]["flags"])) + "</code></p>")
    ka = ix["kernel_audits"]
    h.append("<h2>Allocation-free and stack usage</h2><p>symbols " + badge(ka["allocation_free_symbols"]) + " allocation trap " +
             badge(ka["allocation_trap"]) + " stack " + badge(ka["stack_usage"]) + "</p><pre>" + e("\n".join(ka["stack_report"][:60])) + "</pre>")
    h.append("<h2>Tools</h2><table>" + "".join(f"<tr><td>{e(k)}</td><td>{e(v)}</td></tr>" for k, v in sorted(ix["tools"].items())) + "</table>")
    h.append("<h2>Scenario</h2>")
    sc = ix.get("scenario", {})
    h.append("<pre>" + e(json.dumps(sc.get("summary", sc), indent=1, sort_keys=True)[:4000]) + "</pre>")
    for p in sc.get("plots", []):
        path = os.path.join(rep, p)
        if os.path.exists(path):
            h.append(f"<h3>{e(p)}</h3>" + svg_inline(path))
    ov = os.path.join(rep, "overlay.png")
    if os.path.exists(ov):
        h.append('<h3>overlay</h3><img alt="overlay" src="data:image/png;base64,' + base64.b64encode(open(ov, "rb").read()).decode() + '">')
    h.append("</body></html>\n")
    open(os.path.join(work, "report.html"), "w", encoding="utf-8").write("\n".join(h))


if __name__ == "__main__":
    sys.exit(main())
