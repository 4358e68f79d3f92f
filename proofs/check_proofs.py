#!/usr/bin/env python3
"""Re-checks every machine-checked proof and compares with proofs/results.json.

  gappa   proofs/gappa/*.g: each must be proved (exit 0, no "Error"), and its
          Coq certificate (gappa -Bcoq) must be accepted by coqc.
  coq     proofs/coq/*.v: coqc must accept each file; every Lemma/Theorem ends
          in Qed; no Admitted/admit/Axiom; Print Assumptions of the main
          theorems shows only the standard library's real-number axioms.
  spin    spec/model/mode.pml: every ltl property verified by pan -a with
          "errors: 0" and no trail file (spin and pan exit 0 on violations).
  mutants each mutant of the model or of the margin must break at least one
          property (the checks can fail).
  constants the proofs' constants equal the kernel's (kernel/include/ssm/ssm.h)
          and the kernel sums thresholds in the order the proofs model.

Fails on any failure, and when the proved/total counts differ from
proofs/results.json (--update rewrites it). Verifies: INV-02, INV-03, INV-04,
INV-09, INV-10, INV-11, INV-12, REQ-KER-032, REQ-KER-024
Usage: check_proofs.py [--update] [--work DIR]"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ALLOWED_AXIOMS = {"ClassicalDedekindReals.sig_not_dec", "ClassicalDedekindReals.sig_forall_dec",
                  "FunctionalExtensionality.functional_extensionality_dep"}
MAIN_THEOREMS = ["separation_guaranteed", "skeleton_bound_sound", "mode_monotone", "equality_is_violation"]
problems = []


def run(cmd, cwd=None, timeout=600):
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)


def check_gappa(work):
    res = {"proved": 0, "total": 0, "coq_certificates_checked": 0}
    for name in sorted(os.listdir(os.path.join(ROOT, "proofs/gappa"))):
        if not name.endswith(".g"):
            continue
        path = os.path.join(ROOT, "proofs/gappa", name)
        res["total"] += 1
        r = run(["gappa", path])
        if r.returncode != 0 or "Error" in r.stderr:
            problems.append(f"gappa {name}: not proved: {r.stderr.strip()[-300:]}")
            continue
        res["proved"] += 1
        cert = os.path.join(work, "cert_" + name[:-2] + ".v")
        r = run(["gappa", "-Bcoq", path])
        if r.returncode != 0:
            problems.append(f"gappa -Bcoq {name}: failed")
            continue
        open(cert, "w").write(r.stdout)
        r = run(["coqc", cert], cwd=work)
        if r.returncode != 0:
            problems.append(f"coqc certificate of {name}: {r.stderr.strip()[-300:]}")
            continue
        res["coq_certificates_checked"] += 1
    return res


def check_coq(work):
    res = {"proved": 0, "total": 0, "files": 0}
    src = os.path.join(ROOT, "proofs/coq")
    for name in sorted(os.listdir(src)):
        if not name.endswith(".v"):
            continue
        text = open(os.path.join(src, name)).read()
        body = re.sub(r"\(\*.*?\*\)", "", text, flags=re.S)
        if re.search(r"\b(Admitted|admit|Axiom|Parameter|Hypothesis)\b", body):
            problems.append(f"coq {name}: uses Admitted/admit/Axiom/Parameter/Hypothesis")
        lemmas = len(re.findall(r"^\s*(Lemma|Theorem)\s", body, flags=re.M))
        qeds = len(re.findall(r"\bQed\.", body))
        shutil.copy(os.path.join(src, name), work)
        r = run(["coqc", "-R", ".", "SSM", name], cwd=work)
        res["files"] += 1
        res["total"] += lemmas
        if r.returncode != 0:
            problems.append(f"coqc {name}: {r.stderr.strip()[-400:]}")
            continue
        if qeds != lemmas:
            problems.append(f"coq {name}: {lemmas} lemmas but {qeds} Qed")
        res["proved"] += min(qeds, lemmas)
        mod = name[:-2]
        probe = os.path.join(work, "assumptions_" + mod + ".v")
        with open(probe, "w") as f:
            f.write(f"Require Import SSM.{mod}.\n")
            for t in MAIN_THEOREMS:
                if re.search(rf"\b{t}\b", body):
                    f.write(f"Print Assumptions {t}.\n")
        r = run(["coqc", "-R", ".", "SSM", os.path.basename(probe)], cwd=work)
        if r.returncode != 0:
            problems.append(f"coq {name}: Print Assumptions failed: {r.stderr.strip()[-300:]}")
            continue
        axioms = set(re.findall(r"^(\S+)\s*:", r.stdout, flags=re.M)) - {"Axioms"}
        if "Closed under the global context" not in r.stdout and not axioms:
            problems.append(f"coq {name}: could not read Print Assumptions")
        extra = axioms - ALLOWED_AXIOMS
        if extra:
            problems.append(f"coq {name}: unexpected axioms {sorted(extra)}")
    return res


def spin_properties(model_text):
    return re.findall(r"^\s*ltl\s+(\w+)", model_text, flags=re.M)


def spin_check(model_text, work, tag):
    """Returns {property: verified?}; None if the model does not compile."""
    d = os.path.join(work, "spin_" + tag)
    os.makedirs(d, exist_ok=True)
    open(os.path.join(d, "mode.pml"), "w").write(model_text)
    r = run(["spin", "-a", "mode.pml"], cwd=d)
    if r.returncode != 0 or not os.path.exists(os.path.join(d, "pan.c")):
        return None
    r = run(["gcc", "-O2", "-o", "pan", "pan.c"], cwd=d)
    if r.returncode != 0:
        return None
    out = {}
    for p in spin_properties(model_text):
        for f in os.listdir(d):
            if f.endswith(".trail"):
                os.remove(os.path.join(d, f))
        r = run(["./pan", "-a", "-N", p], cwd=d)
        trail = any(f.endswith(".trail") for f in os.listdir(d))
        out[p] = "errors: 0" in r.stdout and not trail
    return out


MUTANTS = [
    ("hold ignored", "          :: held >= HOLD -> mode = pending_mode; pending = 0", "          :: held >= 0 -> mode = pending_mode; pending = 0"),
    ("escalation delayed", "     :: raw < mode -> mode = raw; pending = 0", "     :: raw < mode -> pending = 0"),
    ("faults not forcing STOP", "  :: fault_active -> mode = SSM_MODE_STOP; pending = 0", "  :: fault_active && 0 -> mode = SSM_MODE_STOP; pending = 0"),
    ("latch cleared by a clear step", "       fault_active = fault || stale || latched_faults;", "       latched_faults = 0; fault_active = fault || stale;"),
]


def check_spin(work):
    path = os.path.join(ROOT, "spec/model/mode.pml")
    text = open(path).read()
    props = spin_properties(text)
    res = {"proved": 0, "total": len(props), "mutants_killed": 0, "mutants": len(MUTANTS)}
    got = spin_check(text, work, "model")
    if got is None:
        problems.append("spin: mode.pml does not compile")
        return res
    for p, ok in got.items():
        if ok:
            res["proved"] += 1
        else:
            problems.append(f"spin: property {p} violated")
    for k, (name, old, new) in enumerate(MUTANTS):
        if old not in text:
            problems.append(f"spin mutant '{name}': pattern not found in mode.pml")
            continue
        m = spin_check(text.replace(old, new), work, f"mutant{k}")
        if m is not None and not all(m.values()):
            res["mutants_killed"] += 1
        else:
            problems.append(f"spin mutant '{name}' survived: the properties do not catch it")
    return res


def header_constants():
    h = open(os.path.join(ROOT, "kernel/include/ssm/ssm.h")).read()
    c = {}
    for m in re.finditer(r"#define\s+(SSM_\w+)\s+([0-9.eE+\-]+)u?\b", h):
        c[m.group(1)] = float(m.group(2))
    return c


def check_constants(work):
    res = {"checked": 0}
    c = header_constants()
    g = open(os.path.join(ROOT, "proofs/gappa/decision.g")).read()
    want = {
        "margin": (float.fromhex(re.search(r"M = (0x[0-9a-fp\-]+);", g).group(1)), c["SSM_SQUARED_MARGIN_M2"]),
        "coordinate": (float(re.search(r"hx in \[-(\d+), (\d+)\]", g).group(2)), c["SSM_MAX_COORD_M"]),
        "offset": (float(re.search(r"hs in \[0, (\d+)\]", g).group(1)), c["SSM_MAX_OFFSET_M"]),
        "skeleton path": (float(re.search(r"ext in \[0, (\d+)\]", g).group(1)),
                          (c["SSM_MAX_HUMAN_TYPES"] - 1) * c["SSM_MAX_LIMB_M"]),
        "hysteresis": (float(re.search(r"hy in \[0, (\d+)\]", g).group(1)), c["SSM_MAX_HYSTERESIS_M"]),
    }
    for name, (proof, kernel) in want.items():
        res["checked"] += 1
        if proof != kernel:
            problems.append(f"constant {name}: proof {proof!r} != kernel {kernel!r}")
    # A smaller margin must not be provable (the margin is needed, the check can fail).
    mutant = os.path.join(work, "decision_small_margin.g")
    open(mutant, "w").write(g.replace("M = 0x1p-30;", "M = 0x1p-36;"))
    r = run(["gappa", mutant])
    res["checked"] += 1
    if r.returncode == 0:
        problems.append("gappa: decision.g is still proved with a margin of 2^-36 (the proof does not depend on M)")
    # The kernel sums and squares exactly as modelled.
    src = open(os.path.join(ROOT, "kernel/src/internal.hpp")).read() + open(os.path.join(ROOT, "kernel/src/monitor.cpp")).read()
    for needle in ["return ((c.h_s_m[i] + c.s_p_m) + c.r_s_m[j]) + extra;",
                   "return (c.h_compen_m[i] + sep_g(c, i, j, extra)) + c.r_compen_m[j];",
                   "inline double inflate_sq(double t) { return t * t + SSM_SQUARED_MARGIN_M2; }",
                   "const double td = m.s_d_m[j][i] + h.ext[i];",
                   "stop_h = stop_h || (d2 <= inflate_sq(td + hy));",
                   "return dx * dx + dy * dy + dz * dz;",
                   "const v2d d2 = dx * dx + dy * dy + dz * dz;"]:
        res["checked"] += 1
        if needle not in src:
            problems.append(f"kernel no longer computes as the proof models: missing `{needle}`")
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--update", action="store_true", help="rewrite proofs/results.json")
    ap.add_argument("--work", help="scratch directory (default: a temporary one)")
    a = ap.parse_args()
    work = a.work or tempfile.mkdtemp(prefix="ssm_proofs_")
    os.makedirs(work, exist_ok=True)
    results = {}
    for tool, fn in (("gappa", check_gappa), ("coq", check_coq), ("spin", check_spin), ("constants", check_constants)):
        print(f"proofs: checking {tool} ...", flush=True)
        results[tool] = fn(work)
        print(f"proofs: {tool}: {json.dumps(results[tool], sort_keys=True)}", flush=True)
    path = os.path.join(ROOT, "proofs/results.json")
    if a.update and problems:
        print("proofs: not updating results.json while something fails")
    elif a.update:
        with open(path, "w") as f:
            json.dump(results, f, indent=1, sort_keys=True)
            f.write("\n")
    else:
        committed = json.load(open(path))
        if committed != results:
            problems.append(f"results differ from proofs/results.json: committed {json.dumps(committed, sort_keys=True)}, now {json.dumps(results, sort_keys=True)}")
    for p in problems:
        print("proofs: FAIL:", p)
    n_ok = sum(r.get("proved", 0) for r in results.values())
    n_all = sum(r.get("total", 0) for r in results.values())
    print(f"proofs: {n_ok} of {n_all} proved; {n_ok} passed, {len(problems)} failed")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
