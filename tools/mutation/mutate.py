#!/usr/bin/env python3
"""Mutation testing of the kernel (kernel/src): single-token mutants, each built
and run against the kernel's own tests. Run on demand, not in the default test
run (one mutant costs a rebuild of one kernel file and the test links).

  mutate.py [--sample N] [--seed S] [--since REV] [--jobs J] [--list] [--out FILE]
            [--kernel-arch x86-64-v3]

--kernel-arch builds the copies with -DSSM_KERNEL_ARCH (REQ-KER-074): the
kernel's x86-64-v3-only code (its AVX branches) is compiled, and so mutated
for real, only then; the default (baseline) build compiles the SSE2 branches.

Operators: relational (< <= > >= == !=, each to its neighbours), logical
(&& ||), arithmetic (+ - * /, binary only), boolean literals, and the integer
and floating-point constants 0, 1, 2 (to a neighbour). A mutant that does not
compile is not counted; a mutant is killed when a kernel test fails or times
out. A mutant of a kernel .cpp file whose every object file (each target compiling
that file, as the tests build it) is byte-identical to the unmutated one is "same object
code": no test can tell it from the original (typically code the build does not compile,
such as the AVX branches on the baseline ISA); it is listed apart and left out of the
score. The copies are checked to recompile identically first; if they do not, the test
is off and such mutants run as any other. Mutants listed in tools/mutation/equivalent.json
(file, code of the line, column, tokens, reason) are reported apart and left out of the score. Writes the score and every
surviving mutant to tools/mutation/results.json, or results-v3.json with --kernel-arch x86-64-v3
(the evidence bundle shows the record of its kernel's ISA),
with the SHA-256 of the mutated files, so that a report can tell a result of
today's kernel from one of an older kernel.
The work happens in copies of the tree under build/mutation (one per job, each
built with Ninja), so the checkout is never modified. For each mutant the tests
are built and run one at a time, the one most likely to fail first, and the
first failure ends the mutant (killed); a survivor ran them all.
Implements: REQ-EVD-005
"""
import argparse
import concurrent.futures
import hashlib
import json
import os
import random
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import source_state  # noqa: E402

FILES = ["kernel/src/monitor.cpp", "kernel/src/config.cpp", "kernel/src/fk.cpp", "kernel/src/internal.hpp",
         "kernel/src/names.cpp", "kernel/src/channel.cpp"]
TESTS = ["test_paper_tables", "test_config_validation", "test_monitor", "test_properties", "test_c_api", "test_alloc_trap",
         "test_fk", "test_channel"]
# The order a mutant's tests run in: the file's own test first, then the
# fastest (test_properties, about 1.3 s, last). Only the speed depends on it.
ORDER = ["test_monitor", "test_c_api", "test_paper_tables", "test_config_validation", "test_alloc_trap", "test_fk",
         "test_channel", "test_properties"]
FIRST = {"kernel/src/config.cpp": "test_config_validation", "kernel/src/fk.cpp": "test_fk",
         "kernel/src/channel.cpp": "test_channel"}
assert sorted(ORDER) == sorted(TESTS)
SWAPS = {"<": ["<=", ">"], "<=": ["<", ">="], ">": [">=", "<"], ">=": [">", "<="], "==": ["!="], "!=": ["=="],
         "&&": ["||"], "||": ["&&"], "+": ["-"], "-": ["+"], "*": ["/"], "/": ["*"], "true": ["false"], "false": ["true"]}
CONSTS = {"0u": ["1u"], "1u": ["0u", "2u"], "2u": ["1u", "3u"], "0.0": ["1.0"], "1.0": ["0.0", "2.0"], "0": ["1"], "1": ["0", "2"]}
TOKEN = re.compile(r"//[^\n]*|/\*.*?\*/|\"(?:\\.|[^\"\\])*\"|'(?:\\.|[^'\\])*'|#[^\n]*|"
                   r"0x[0-9A-Fa-f]+[uUlL]*|\d+\.\d*(?:[eE][-+]?\d+)?|\d+[uUlL]*|[A-Za-z_]\w*|"
                   r"<<=|>>=|->|\+\+|--|<<|>>|<=|>=|==|!=|&&|\|\||[-+*/%<>=!&|^~?:;,.(){}\[\]]|\s+", re.S)
UNARY_BEFORE = {"(", ",", "=", "return", "?", ":", "[", "{", "}", ";", "<", ">", "<=", ">=", "==", "!=", "&&", "||", "+", "-", "*",
                "/", "!", "+=", "-=", "*=", "/="}


def mutants_of(rel_path):
    text = open(os.path.join(ROOT, rel_path)).read()
    toks = [(m.start(), m.group(0)) for m in TOKEN.finditer(text)]
    out = []
    prev = None
    in_cast = False  # between static_cast< and its >
    for k, (pos, tok) in enumerate(toks):
        if tok.isspace() or tok.startswith(("//", "/*", "#", '"', "'")):
            continue
        line = text.count("\n", 0, pos) + 1
        src_line = text.splitlines()[line - 1]
        skip = "static_assert" in src_line or "template" in src_line or "#" in src_line.split("//")[0][:1]
        nxt = next((t for _, t in toks[k + 1:] if not t.isspace()), None)
        cands = []
        if tok in SWAPS and not skip:
            binary = tok not in ("+", "-", "*") or (prev is not None and prev not in UNARY_BEFORE)
            # < and > of casts and templates are not comparisons.
            if tok == "<" and prev in ("static_cast", "reinterpret_cast", "const_cast", "template"):
                binary = False
                in_cast = True
            elif tok == ">" and in_cast:
                binary = False
                in_cast = False
            if tok == "*" and (nxt in (")", ",", ">") or prev in ("const", "double", "char", "void", "uint32_t")):
                binary = False
            if binary or tok in ("true", "false"):
                cands = SWAPS[tok]
        elif tok in CONSTS and not skip and prev not in ("[",) and nxt != "]":
            cands = CONSTS[tok]
        # Where the token stands, independent of the line number: the code of
        # its line and its column in the stripped line (equivalent.json keys).
        code = src_line.strip()
        # With the two lines before it: a loop header written twice in a file is two places.
        before = [l.strip() for l in text.splitlines()[:line - 1] if l.strip()][-2:]
        code = " \u23ce ".join(before + [code])
        col = pos - (text.rfind("\n", 0, pos) + 1) - (len(src_line) - len(src_line.lstrip()))
        for c in cands:
            out.append({"file": rel_path, "line": line, "pos": pos, "old": tok, "new": c, "code": code, "col": col,
                        "mutation": f"{tok} -> {c} in `{src_line.strip()[:100]}`"})
        prev = tok
    return out


BUILD_FLAGS = ["-G", "Ninja", "-DCMAKE_BUILD_TYPE=RelWithDebInfo", "-DSSM_SANITIZE=ON", "-DSSM_BUILD_BENCH=OFF"]
TEST_ENV = {"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=1", "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1"}


def sh(cmd, cwd, timeout=None):
    try:
        r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout,
                           env=dict(os.environ, **TEST_ENV))
        return r.returncode, r.stdout + r.stderr
    except subprocess.TimeoutExpired:
        return 124, "timeout"


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sample", type=int, default=0, help="run N mutants drawn at random (0: all)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2,
                    help="mutants built and tested at once, each in its own copy of the tree")
    ap.add_argument("--list", action="store_true", help="list the mutants and stop")
    ap.add_argument("--rerun", metavar="RESULTS",
                    help="run only the survivors listed in RESULTS (matched by file, tokens and the line's code); "
                         "a partial run, so INCOMPLETE; writes build/mutation/rerun.json unless --out")
    ap.add_argument("--since", metavar="REV",
                    help="run only the mutants on lines added or changed since the commit REV (the new code; "
                         "with --sample, a sample of those); a partial run, so INCOMPLETE; writes "
                         "build/mutation/since.json unless --out")
    ap.add_argument("--out", default=None)
    ap.add_argument("--kernel-arch", default="", choices=["", "x86-64-v3"],
                    help="build the copies with -DSSM_KERNEL_ARCH=ARCH (default: the baseline ISA); with x86-64-v3 a full run "
                         "writes tools/mutation/results-v3.json unless --out")
    a = ap.parse_args()
    BUILD_FLAGS.append(f"-DSSM_KERNEL_ARCH={a.kernel_arch}")
    if a.out is None:
        # A full run is the record of its ISA (the evidence bundle reads the one of its kernel's ISA).
        full = "tools/mutation/results-v3.json" if a.kernel_arch == "x86-64-v3" else "tools/mutation/results.json"
        a.out = os.path.join(ROOT, "build/mutation/rerun.json" if a.rerun else
                             "build/mutation/since.json" if a.since else full)
    if a.sample < 0:
        ap.error("--sample must be >= 0")
    return ap, a


def matches(e, m):
    return e["file"] == m["file"] and e["code"] == m["code"] and e["col"] == m["col"] and e["old"] == m["old"] \
        and e["new"] == m["new"]


def load_equivalents(ap, allm, arch=""):
    """tools/mutation/equivalent.json; each entry must name exactly one mutant of today's source. An entry
    with "kernel_arch" (its reason holds for that ISA's build only) applies only to a run of that ISA."""
    equiv = [e for e in json.load(open(os.path.join(ROOT, "tools/mutation/equivalent.json")))["equivalent"]
             if e.get("kernel_arch", arch) == arch]
    for e in equiv:
        n = sum(1 for m in allm if matches(e, m))
        if n > 1:
            ap.error(f"equivalent.json: {e['file']}:{e['line']} {e['old']} -> {e['new']} names {n} mutants; add context")
        if n == 0:
            print(f"mutate: equivalent.json: {e['file']}:{e['line']} {e['old']} -> {e['new']} no longer matches the "
                  "source (the line changed): not applied, review it", flush=True)
    return equiv


def changed_lines(ap, rev):
    """{file: set of line numbers} of the kernel files' lines added or changed since rev (working tree)."""
    r = subprocess.run(["git", "-C", ROOT, "diff", "-U0", rev, "--"] + FILES, capture_output=True, text=True)
    if r.returncode != 0:
        ap.error(f"--since {rev}: {r.stderr.strip()}")
    out, cur = {}, None
    for line in r.stdout.splitlines():
        if line.startswith("+++ "):
            cur = line[6:] if line.startswith("+++ b/") else None
        m = re.match(r"@@ -\S+ \+(\d+)(?:,(\d+))? @@", line)
        if m and cur:
            start, n = int(m.group(1)), int(m.group(2) or "1")
            out.setdefault(cur, set()).update(range(start, start + n))
    return out


def choose(ap, a, allm):
    """All mutants, a seeded sample, those of the new code, or the survivors of an earlier results file."""
    pool = allm
    if a.since:
        lines = changed_lines(ap, a.since)
        pool = [m for m in allm if m["line"] in lines.get(m["file"], ())]
        print(f"mutate: {len(pool)} mutants on the lines changed since {a.since}", flush=True)
    chosen = pool if a.sample == 0 else sorted(random.Random(a.seed).sample(pool, min(a.sample, len(pool))), key=lambda m: m["id"])
    if a.rerun:
        # Matched by file, tokens and the code of the line, not its number: tests
        # added since move no kernel line, but kernel edits elsewhere in the file do.
        key = lambda m: (m["file"], m["old"], m["new"], m["mutation"])
        try:
            wanted = {key(m) for m in json.load(open(a.rerun))["survivors"]}
        except (OSError, ValueError, KeyError, TypeError) as ex:
            ap.error(f"--rerun {a.rerun}: not a mutation results file ({ex})")
        chosen = [m for m in allm if key(m) in wanted]
        # A line with the same token twice gives two mutants with one description: both run.
        gone = wanted - {key(m) for m in chosen}
        if gone:
            print(f"mutate: {len(gone)} of the survivors in {a.rerun} no longer match the source", flush=True)
        os.makedirs(os.path.dirname(a.out), exist_ok=True)
    return chosen


def prepare(work, src, build, jobs):
    """A copy of the tracked tree, configured and built as scripts/test.sh builds it (ASan and UBSan,
    which also catch a loop bound mutated past an array), whose unmutated tests must pass.
    Returns the baseline objects (baseline_objects), or None (the log printed)."""
    shutil.rmtree(src, ignore_errors=True)
    shutil.rmtree(build, ignore_errors=True)
    files = subprocess.run(["git", "-C", ROOT, "ls-files"], capture_output=True, text=True, check=True).stdout.split()
    for f in files:
        os.makedirs(os.path.dirname(os.path.join(src, f)) or src, exist_ok=True)
        if os.path.isfile(os.path.join(ROOT, f)):
            shutil.copy(os.path.join(ROOT, f), os.path.join(src, f))  # fresh mtimes: no stale object survives a rerun
    rc, log = sh(["cmake", "-S", src, "-B", build] + BUILD_FLAGS, work)
    if rc != 0:
        print(log[-2000:])
        return None
    rc, log = sh(["cmake", "--build", build, "-j", str(jobs), "--target"] + TESTS, work)
    if rc != 0:
        print(log[-2000:])
        return None
    rc, log = sh(["ctest", "--test-dir", build, "-R", "^(" + "|".join(TESTS) + ")$", "-j", str(jobs)], work, 900)
    if rc != 0:
        print("mutate: the unmutated kernel fails its tests:\n" + log[-2000:])
        return None
    return baseline_objects(src, build)


def objects_of(build, rel_path):
    """{object path relative to build: SHA-256} of every object file compiled from the kernel
    source rel_path (one per target that compiles it); {} for a header."""
    if not rel_path.endswith(".cpp"):
        return {}
    name = os.path.basename(rel_path) + ".o"
    out = {}
    for d, _, files in os.walk(os.path.join(build, "kernel")):
        if name in files and os.path.basename(d) == "src":
            p = os.path.join(d, name)
            out[os.path.relpath(p, build)] = hashlib.sha256(open(p, "rb").read()).hexdigest()
    return out


def rebuilt_objects(build, base):
    """The objects of base rebuilt from the source as it is now: their hashes, or None when one fails."""
    rc, _ = sh(["cmake", "--build", build, "-j", "1", "--target"] + sorted(base), os.path.dirname(build), 600)
    if rc != 0:
        return None
    return {o: hashlib.sha256(open(os.path.join(build, o), "rb").read()).hexdigest() for o in base}


def baseline_objects(src, build):
    """{kernel .cpp: its objects' hashes} of the unmutated copy, when recompiling a file unchanged
    gives the same bytes (checked on each file: rewritten, so rebuilt); {} when it does not."""
    base = {}
    for f in FILES:
        objs = objects_of(build, f)
        if not objs:
            continue
        path = os.path.join(src, f)
        text = open(path).read()
        open(path, "w").write(text)  # a new mtime: the objects are rebuilt
        if rebuilt_objects(build, objs) != objs:
            print(f"mutate: {f} does not recompile to the same object code: the same-object test is off", flush=True)
            return {}
        base[f] = objs
    return base


def run_one(m, src, build, equiv, base):
    """Applies one mutant, builds and runs the kernel tests one by one until one fails, restores
    the file: 'killed', 'equivalent' (a listed one that survives), 'SURVIVED', 'does not compile'
    or 'same object code' (every object of the mutated file as base has it: untestable)."""
    path = os.path.join(src, m["file"])
    orig = open(path).read()
    assert orig[m["pos"]:m["pos"] + len(m["old"])] == m["old"]
    open(path, "w").write(orig[:m["pos"]] + m["new"] + orig[m["pos"] + len(m["old"]):])
    first = FIRST.get(m["file"], ORDER[0])
    try:
        objs = base.get(m["file"])
        if objs:
            now = rebuilt_objects(build, objs)
            if now is None:
                return "does not compile", None
            if now == objs:
                return "same object code", None
        for test in [first] + [t for t in ORDER if t != first]:
            rc, _ = sh(["cmake", "--build", build, "-j", "1", "--target", test], os.path.dirname(build), 600)
            if rc != 0:  # the kernel, or a white-box test including a mutated internal.hpp
                return "does not compile", None
            rc, _ = sh(["ctest", "--test-dir", build, "-R", f"^{test}$", "--timeout", "120"], os.path.dirname(build), 900)
            if rc != 0:
                return "killed", None
        eq = next((e for e in equiv if matches(e, m)), None)
        return ("equivalent", eq["reason"]) if eq else ("SURVIVED", None)
    finally:
        open(path, "w").write(orig)


def sources_sha256(root):
    """SHA-256 over the mutated files (name and content, in FILES order)."""
    h = hashlib.sha256()
    for f in FILES:
        h.update(f.encode() + b"\0" + open(os.path.join(root, f), "rb").read() + b"\0")
    return h.hexdigest()


def write_result(a, state, allm, chosen, outcome):
    killed, survived, failed_build, equivalent, same = (outcome[k] for k in ("killed", "SURVIVED", "does not compile",
                                                                            "equivalent", "same object code"))
    compiled = len(killed) + len(survived)
    score = len(killed) / compiled if compiled else 0.0
    result = {"tool": "tools/mutation/mutate.py", "source": state, "mutants_total": len(allm),
              "sample": a.sample, "seed": a.seed, "rerun_of": a.rerun, "since": a.since, "run": len(chosen),
              "not_compiling": len(failed_build), "same_object_code": len(same),
              "same_object_mutants": [{k: m[k] for k in ("file", "line", "mutation")} for m in same],
              "compiled": compiled, "killed": len(killed), "equivalent": len(equivalent), "score": score,
              # A sample never passes: the target is on every mutant.
              "verdict": ("PASS" if score >= 0.95 else "FAIL") if len(chosen) == len(allm) else "INCOMPLETE", "target": 0.95,
              "survivors": [{k: m[k] for k in ("file", "line", "old", "new", "mutation")} for m in survived],
              "equivalent_mutants": [{k: m[k] for k in ("file", "line", "mutation", "reason")} for m in equivalent],
              "tests": TESTS, "build": BUILD_FLAGS, "files": FILES, "files_sha256": a.files_sha256,
              "jobs": a.jobs, "wall_s": round(a.wall_s)}
    with open(a.out + ".tmp", "w") as f:
        json.dump(result, f, indent=1, sort_keys=True)
        f.write("\n")
    os.replace(a.out + ".tmp", a.out)
    print(f"mutate: score {score:.1%} ({len(killed)} killed of {compiled} counted; {len(survived)} survived, "
          f"{len(equivalent)} equivalent, {len(same)} same object code, {len(failed_build)} did not compile); {a.out}")
    return score


def main():
    ap, a = parse_args()
    allm = [m for f in FILES for m in mutants_of(f)]
    for k, m in enumerate(allm):
        m["id"] = k
    if a.list:
        for m in allm:
            print(f"{m['id']}: {m['file']}:{m['line']}: {m['mutation']}")
        print(f"{len(allm)} mutants")
        return 0
    equiv = load_equivalents(ap, allm, a.kernel_arch)
    chosen = choose(ap, a, allm)
    # The source state of the copy that is mutated, taken before copying (the
    # checkout may change while the run goes on).
    state = source_state.state()
    a.files_sha256 = sources_sha256(ROOT)
    work = os.path.join(ROOT, "build/mutation")
    jobs = max(1, min(a.jobs, len(chosen)))
    dirs = [(os.path.join(work, f"src{w}"), os.path.join(work, f"build{w}")) for w in range(jobs)]
    print(f"mutate: {len(chosen)} of {len(allm)} mutants in {jobs} copies of the tree; configuring and building "
          "the kernel tests once in each", flush=True)
    os.makedirs(work, exist_ok=True)
    with concurrent.futures.ThreadPoolExecutor(jobs) as ex:
        bases = list(ex.map(lambda d: prepare(work, d[0], d[1], max(1, a.jobs // jobs)), dirs))
    if any(b is None for b in bases):
        return 2
    if sources_sha256(dirs[0][0]) != a.files_sha256:
        print("mutate: the kernel sources changed while they were copied; run again", flush=True)
        return 2
    # Contiguous shares keep a worker's successive mutants in one file (one object rebuilt each).
    share = [chosen[w * len(chosen) // jobs:(w + 1) * len(chosen) // jobs] for w in range(jobs)]
    verdicts = {}
    start = time.time()

    def work_on(w):
        src, build = dirs[w]
        for m in share[w]:
            verdict, reason = run_one(m, src, build, equiv, bases[w])
            verdicts[m["id"]] = (verdict, reason)
            n, el = len(verdicts), time.time() - start
            print(f"mutate: {n}/{len(chosen)} {m['file']}:{m['line']} {m['old']} -> {m['new']}: {verdict} "
                  f"({el / n:.1f} s each, {el / n * (len(chosen) - n) / 60:.0f} min to go)", flush=True)

    with concurrent.futures.ThreadPoolExecutor(jobs) as ex:
        list(ex.map(work_on, range(jobs)))  # re-raises a worker's error
    a.wall_s = time.time() - start
    outcome = {"killed": [], "SURVIVED": [], "does not compile": [], "equivalent": [], "same object code": []}
    for m in chosen:
        verdict, reason = verdicts[m["id"]]
        outcome[verdict].append(dict(m, reason=reason) if verdict == "equivalent" else m)
    score = write_result(a, state, allm, chosen, outcome)
    return 0 if score >= 0.95 else 1


if __name__ == "__main__":
    sys.exit(main())
