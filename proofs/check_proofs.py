#!/usr/bin/env python3
"""Re-checks every machine-checked proof and compares with proofs/results.json.

  gappa   proofs/gappa/*.g: each must be proved (exit 0, no "Error"), and its
          Coq certificate (gappa -Bcoq) must be accepted by coqc.
  coq     proofs/coq/*.v: coqc must accept each file; every Lemma/Theorem ends
          in Qed; no Admitted/admit/Axiom; Print Assumptions of the main
          theorems shows only the standard library's real-number axioms.
  spin    spec/model/mode.pml and spec/model/channel.pml: every ltl property
          verified by pan -a with "errors: 0" and no trail file (spin and pan
          exit 0 on violations); every `witness_` property must be violated
          (the states the properties speak of are reachable).
  mutants each mutant of the model or of the margin must break at least one
          property (the checks can fail).
  static  every Gappa range hypothesis appears once per name and equals the
          kernel's range (kernel/include/ssm/ssm.h; derived bounds must contain
          what the kernel guarantees); every free variable has one; every
          expression the proofs model is parsed from the kernel's source and
          compared operation by operation (order, rounding) with the proof's;
          the same for the speed table's formula in the configuration adapter
          (iso15066.cpp) against its ranges (iso15066.hpp).
  margin  decision.g with a smaller margin must not be provable.
  filter  proofs/coq/Filter.v with a slack of 2^-40 must not be accepted.
  --self-test plants a mutant for each static refusal and requires it.

Fails on any failure, and when the proved/total counts differ from
proofs/results.json (--update rewrites it). Verifies: INV-02, INV-03, INV-04,
INV-09, INV-10, INV-11, INV-12, INV-13, REQ-KER-032, REQ-KER-024, REQ-KER-072,
REQ-KER-008 (Filter.v)
Implements: REQ-PRF-001 (the static refusals)
Usage: check_proofs.py [--update] [--work DIR]"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from fractions import Fraction

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Flocq (proofs/coq/Directed.v) adds excluded middle, as its rounding model uses it.
ALLOWED_AXIOMS = {"ClassicalDedekindReals.sig_not_dec", "ClassicalDedekindReals.sig_forall_dec",
                  "FunctionalExtensionality.functional_extensionality_dep", "Classical_Prop.classic"}
MAIN_THEOREMS = ["separation_guaranteed", "skeleton_bound_sound", "reach_bound_sound", "two_bounds_sound",
                 "mode_monotone", "equality_is_violation", "table_entry_sound", "table_entry_sound_iso13855",
                 "direction_sound", "velocity_check_sound", "fallback_sound", "filter_sound",
                 "filter_sound_present"]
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


def spin_check(model_text, work, tag, stop_unless=None):
    """Returns {property: verified?}; None if the model does not compile.
    With stop_unless (a function of property and result), stops at the
    first property for which it is false (a mutant needs one)."""
    d = os.path.join(work, "spin_" + tag)
    os.makedirs(d, exist_ok=True)
    open(os.path.join(d, "model.pml"), "w").write(model_text)
    r = run(["spin", "-a", "model.pml"], cwd=d)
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
        if stop_unless is not None and not stop_unless(p, out[p]):
            break
    return out


MODE_MUTANTS = [
    ("hold ignored", "          :: held >= HOLD -> mode = pending_mode; pending = 0", "          :: held >= 0 -> mode = pending_mode; pending = 0"),
    ("escalation delayed", "     :: raw < mode -> mode = raw; pending = 0", "     :: raw < mode -> pending = 0"),
    ("faults not forcing STOP", "  :: fault_active -> mode = SSM_MODE_STOP; pending = 0", "  :: fault_active && 0 -> mode = SSM_MODE_STOP; pending = 0"),
    ("latch cleared by a clear step", "       fault_active = fault || stale || latched_faults;", "       latched_faults = 0; fault_active = fault || stale;"),
]
CHANNEL_MUTANTS = [
    ("repeat accepted", ":: have_seq && m_seq == last_seq -> result = SSM_CHAN_REPEATED", ":: have_seq && m_seq == last_seq -> result = SSM_CHAN_OK"),
    ("loss not reported", ":: have_seq && m_seq != last_seq + 1 -> result = SSM_CHAN_LOST", ":: have_seq && m_seq != last_seq + 1 && 0 -> result = SSM_CHAN_LOST"),
    ("no delay check", "(m_send > now || now - m_send > MAXDELAY)", "(m_send > now)"),
    ("timeout ignored", "    :: pending || timed_out || !have_valid -> mode = STOP; holding = 0", "    :: pending || !have_valid -> mode = STOP; holding = 0"),
    ("no hold after a fault", "            :: now - clear_since >= HOLD -> mode = RUN; holding = 0", "            :: now - clear_since >= 0 -> mode = RUN; holding = 0"),
    ("older message accepted", "(m_seq < last_seq || m_send < last_send) -> result = SSM_CHAN_REORDERED", "(m_seq < last_seq || m_send < last_send) -> result = SSM_CHAN_OK"),
]
MODELS = [("spec/model/mode.pml", MODE_MUTANTS), ("spec/model/channel.pml", CHANNEL_MUTANTS)]


def model_holds(got, witnesses):
    """Every property verified and every witness violated."""
    return all(ok != (p in witnesses) for p, ok in got.items())


def check_spin(work):
    res = {"proved": 0, "total": 0, "witnesses": 0, "mutants_killed": 0, "mutants": 0}
    for rel, mutants in MODELS:
        name = os.path.basename(rel)
        text = open(os.path.join(ROOT, rel)).read()
        props = spin_properties(text)
        witnesses = {p for p in props if p.startswith("witness_")}
        res["total"] += len(props) - len(witnesses)
        res["mutants"] += len(mutants)
        got = spin_check(text, work, name)
        if got is None:
            problems.append(f"spin: {name} does not compile")
            continue
        for p, ok in got.items():
            if p in witnesses:
                if ok:
                    problems.append(f"spin: {name} witness {p} holds: what it witnesses is unreachable")
                else:
                    res["witnesses"] += 1
            elif ok:
                res["proved"] += 1
            else:
                problems.append(f"spin: {name} property {p} violated")
        for k, (what, old, new) in enumerate(mutants):
            if old not in text:
                problems.append(f"spin mutant '{what}': pattern not found in {name}")
                continue
            m = spin_check(text.replace(old, new), work, f"{name}_mutant{k}",
                           stop_unless=lambda p, ok: ok != (p in witnesses))
            if m is not None and not model_holds(m, witnesses):
                res["mutants_killed"] += 1
            else:
                problems.append(f"spin mutant '{what}' survived: the properties of {name} do not catch it")
    return res


ISO_HEADER = "adapters/config/include/ssm/config/iso15066.hpp"


def header_constants(root):
    """The kernel's #define constants (ssm.h) and the speed table's
    constexpr ranges (the adapter's iso15066.hpp)."""
    h = open(os.path.join(root, "kernel/include/ssm/ssm.h")).read()
    c = {}
    for m in re.finditer(r"#define\s+(SSM_\w+)\s+([0-9.eE+\-]+)u?\b", h):
        c[m.group(1)] = float(m.group(2))
    a = open(os.path.join(root, ISO_HEADER)).read()
    for m in re.finditer(r"constexpr double (kIso\w+) = ([0-9.eE+\-]+);", a):
        c[m.group(1)] = float(m.group(2))
    return c


# ------------------------------------------------------------------ static ties
# Each Gappa file's range hypotheses, as functions of the kernel's constants
# (ssm.h). A hypothesis must be on this list, appear exactly once, and equal
# the kernel's range ("exact"), or contain the bound the kernel guarantees
# ("contains", for a derived error bound).
COORD = ("exact", lambda c: (-c["SSM_MAX_COORD_M"], c["SSM_MAX_COORD_M"]))
OFFSET = ("exact", lambda c: (0.0, c["SSM_MAX_OFFSET_M"]))
PATH = ("exact", lambda c: (0.0, (c["SSM_MAX_HUMAN_TYPES"] - 1) * c["SSM_MAX_LIMB_M"]))
HYS = ("exact", lambda c: (0.0, c["SSM_MAX_HYSTERESIS_M"]))


def path_rounding(c):
    """|L - ext|: at most SSM_MAX_HUMAN_TYPES nested roundings (Floyd-Warshall
    depth) of non-negative sums, each relative error 2^-53, of a value at most
    PATH (proofs/README.md)."""
    depth = c["SSM_MAX_HUMAN_TYPES"]
    top = (c["SSM_MAX_HUMAN_TYPES"] - 1) * c["SSM_MAX_LIMB_M"]
    u = Fraction(1, 2 ** 53)
    e = Fraction(top) * ((1 + u) ** int(depth) - 1) / (1 - u) ** int(depth)  # exact
    return (-float(e), float(e))


def iso_largest(c):
    """The largest formula value over the table's ranges: v_h (2 T + v/a) +
    v T' + max(v^2/(2a), D) + 3 D with every term at its bound (all terms are
    non-negative and grow with each input)."""
    v, t, d, a = c["kIsoMaxSpeed"], c["kIsoMaxTime"], c["kIsoMaxDistance"], c["kIsoMinDeceleration"]
    top = v * (2 * t + max(v / a, t)) + v * 2 * t + max(v * v / (2 * a), d) + 3 * d
    return (0.0, top)


ISO_SPEED = ("exact", lambda c: (0.0, c["kIsoMaxSpeed"]))
ISO_TIME = ("exact", lambda c: (0.0, c["kIsoMaxTime"]))
ISO_DIST = ("exact", lambda c: (0.0, c["kIsoMaxDistance"]))
ISO_COMMON = dict(s=("exact", lambda c: (0.0, 1.0)), phi=("exact", lambda c: (0.0, 1.0)), vr=ISO_SPEED, vh=ISO_SPEED, tr0=ISO_TIME, lat=ISO_TIME,
                  c=ISO_DIST, zd=ISO_DIST, zr=ISO_DIST)

RANGES = {
    "decision.g": dict({v: COORD for v in ("hx", "hy", "hz", "rx", "ry", "rz")},
                       **{v: OFFSET for v in ("hs", "sp", "rs", "ex", "hc", "rc")},
                       ext=PATH, hys=HYS, **{"L - ext": ("contains", path_rounding)}),
    "squared_distance.g": {v: COORD for v in ("hx", "hy", "hz", "rx", "ry", "rz")},
    "squared_threshold.g": dict({v: OFFSET for v in ("hs", "sp", "rs", "ex", "hc", "rc")},
                                ext=PATH, hys=HYS, **{"L - ext": ("contains", path_rounding)}),
    # The reachability bound's widening: the reach speed as validated, the age
    # in nanoseconds up to the largest gap (reach_of returns before a larger one).
    "reach_extent.g": {"v": ("exact", lambda c: (0.0, c["SSM_MAX_REACH_SPEED_M_S"])),
                       "a": ("exact", lambda c: (0.0, c["SSM_MAX_AGE_S"] * 1e9))},
    # The iso15066 speed table (adapter, REQ-CFG-014): the ranges
    # derive_iso15066 enforces (iso15066.hpp); s = k/(n-1) is in [0, 1].
    "iso_table_decel.g": dict(ISO_COMMON, a=("exact", lambda c: (c["kIsoMinDeceleration"],
                                                                  c["kIsoMaxDeceleration"]))),
    "iso_table_given.g": dict(ISO_COMMON, ts=ISO_TIME, ss=ISO_DIST),
    "iso_table_margin.g": {"y": ("contains", iso_largest)},
}
# Named constants of the proofs and the kernel constant each one is.
CONSTANTS = {"M": "SSM_SQUARED_MARGIN_M2", "m": "kIsoTableMargin"}

# Expression ties: (kernel file, regex whose group 1 is the kernel's C
# expression, {C text: Gappa name}, Gappa files, Gappa name, Gappa names
# inlined into it before comparing).
XY = [("hx", "hx"), ("hy", "hy"), ("hz", "hz"), ("rx", "rx"), ("ry", "ry"), ("rz", "rz")]
XYV = [("loadv(h.x + i)", "hx"), ("loadv(h.y + i)", "hy"), ("loadv(h.z + i)", "hz"), ("rx", "rx"),
       ("ry", "ry"), ("rz", "rz")]
DIST = ("decision.g", "squared_distance.g")
THR = ("decision.g", "squared_threshold.g")
ISO_SRC = "adapters/config/src/iso15066.cpp"
ISO_G = ("iso_table_decel.g", "iso_table_given.g")
ISO_FORMULA = [("v_h", "vh"), ("t.T_r", "Tr"), ("t.S_r", "Sr"), ("t.C", "c"), ("t.Z_d", "zd"), ("t.Z_r", "zr")]
TIES = [
    ("kernel/src/monitor.cpp", r"const double dx = (hx - rx);", XY, DIST, "dx", ()),
    ("kernel/src/monitor.cpp", r"const double dy = (hy - ry);", XY, DIST, "dy", ()),
    ("kernel/src/monitor.cpp", r"const double dz = (hz - rz);", XY, DIST, "dz", ()),
    ("kernel/src/monitor.cpp", r"return (dx \* dx \+ dy \* dy \+ dz \* dz);", [], DIST, "d2", ()),
    # Every vector distance of the kernel, whatever it is now (a second pass
    # that computed its own would be tied too).
    ("kernel/src/monitor.cpp", r"const vd dx = ([^;]*);", XYV, DIST, "dx", ()),
    ("kernel/src/monitor.cpp", r"const vd dy = ([^;]*);", XYV, DIST, "dy", ()),
    ("kernel/src/monitor.cpp", r"const vd dz = ([^;]*);", XYV, DIST, "dz", ()),
    ("kernel/src/monitor.cpp", r"const vd d2 = ([^;]*);", [], DIST, "d2", ()),
    ("kernel/src/internal.hpp", r"inline double sep_g\([^)]*\) \{\s*return ([^;]*);",
     [("c.h_s_m[i]", "hs"), ("c.s_p_m", "sp"), ("c.r_s_m[j]", "rs"), ("extra", "ex")], THR, "sg", ()),
    ("kernel/src/internal.hpp", r"inline double sep_d\([^)]*\) \{\s*return ([^;]*);",
     [("sep_g(c, i, j, extra)", "sg"), ("c.h_compen_m[i]", "hc"), ("c.r_compen_m[j]", "rc")], THR, "sd", ()),
    ("kernel/src/internal.hpp", r"inline double sep_d_red\([^)]*\) \{\s*return ([^;]*);",
     [("c.h_s_m[i]", "hs"), ("c.s_p_red_m", "sp"), ("c.r_s_m[j]", "rs"), ("extra", "ex"),
      ("c.h_compen_m[i]", "hc"), ("c.r_compen_m[j]", "rc")], THR, "sd", ("sg",)),
    ("kernel/src/monitor.cpp", r"const double td = (m\.s_d_m\[j\]\[i\] \+ h\.ext\[i\]);",
     [("m.s_d_m[j][i]", "sd"), ("h.ext[i]", "ext")], THR, "td", ()),
    ("kernel/src/monitor.cpp", r"const double tr = (m\.s_d_red_m\[j\]\[i\] \+ h\.ext\[i\]);",
     [("m.s_d_red_m[j][i]", "sd"), ("h.ext[i]", "ext")], THR, "td", ()),
    ("kernel/src/monitor.cpp", r"bool sh = d2 <= inflate_sq\((td \+ hys)\);",
     [("td", "td"), ("hys", "hys")], THR, "th", ()),
    ("kernel/src/monitor.cpp", r"bool rh = d2 <= inflate_sq\((tr \+ hys)\);",
     [("tr", "td"), ("hys", "hys")], THR, "th", ()),
    # The reachability bound beside the skeleton's (REQ-KER-072): the same
    # thresholds widened by its ext (aext, within 2^-41 of the real widening:
    # reach_extent.g), with and without the hysteresis.
    ("kernel/src/monitor.cpp", r"const double ta = (m\.s_d_m\[j\]\[i\] \+ h\.aext\[i\]);",
     [("m.s_d_m[j][i]", "sd"), ("h.aext[i]", "ext")], THR, "td", ()),
    ("kernel/src/monitor.cpp", r"const double tra = (m\.s_d_red_m\[j\]\[i\] \+ h\.aext\[i\]);",
     [("m.s_d_red_m[j][i]", "sd"), ("h.aext[i]", "ext")], THR, "td", ()),
    ("kernel/src/monitor.cpp", r"sh = sh && a2 <= inflate_sq\((ta \+ hys)\);",
     [("ta", "td"), ("hys", "hys")], THR, "th", ()),
    ("kernel/src/monitor.cpp", r"rh = rh && a2 <= inflate_sq\((tra \+ hys)\);",
     [("tra", "td"), ("hys", "hys")], THR, "th", ()),
    ("kernel/src/monitor.cpp", r"const double ta = (sep_level\(c, i, j, m\.pair_extra_m\[j\]\[i\], sp\) \+ h\.aext\[i\]);",
     [("sep_level(c, i, j, m.pair_extra_m[j][i], sp)", "sd"), ("h.aext[i]", "ext")], THR, "td", ()),
    ("kernel/src/monitor.cpp", r"in = in && a2 <= inflate_sq\((ta \+ hys)\);",
     [("ta", "td"), ("hys", "hys")], THR, "th", ()),
    ("kernel/src/monitor.cpp", r"ext = (m\.cfg\.reach_speed_m_s \* \(static_cast<double>\(age\) \* 1e-9\));",
     [("m.cfg.reach_speed_m_s", "v"), ("static_cast<double>(age)", "a"), ("1e-9", "k")], ("reach_extent.g",), "e", ()),
    ("kernel/src/monitor.cpp", r"mon->s_d_hys2\[j\]\[i\] = inflate_sq\((td \+ hys)\);",
     [("td", "td"), ("hys", "hys")], THR, "th", ()),
    ("kernel/src/monitor.cpp", r"mon->s_d_red_hys2\[j\]\[i\] = inflate_sq\((tr \+ hys)\);",
     [("tr", "td"), ("hys", "hys")], THR, "th", ()),
    # The iso15066 speed levels (REQ-KER-071): the same threshold with S_p
    # replaced by the level's distance (sp in [0, SSM_MAX_OFFSET_M], as the
    # kernel validates the table), widened by ext and the hysteresis.
    ("kernel/src/internal.hpp", r"inline double sep_level\([^)]*\) \{\s*return ([^;]*);",
     [("c.h_s_m[i]", "hs"), ("sp", "sp"), ("c.r_s_m[j]", "rs"), ("extra", "ex"),
      ("c.h_compen_m[i]", "hc"), ("c.r_compen_m[j]", "rc")], THR, "sd", ("sg",)),
    ("kernel/src/monitor.cpp", r"const double td = (sep_level\(c, i, j, m\.pair_extra_m\[j\]\[i\], sp\) \+ h\.ext\[i\]);",
     [("sep_level(c, i, j, m.pair_extra_m[j][i], sp)", "sd"), ("h.ext[i]", "ext")], THR, "td", ()),
    ("kernel/src/monitor.cpp", r"bool in = d2 <= inflate_sq\((td \+ hys)\);",
     [("td", "td"), ("hys", "hys")], THR, "th", ()),
    ("kernel/src/internal.hpp", r"inline double inflate_sq\(double t\) \{ return ([^;]*); \}",
     [("t", "th"), ("SSM_SQUARED_MARGIN_M2", "M")], THR, "T2", ()),
    # The iso15066 speed table (adapter, REQ-CFG-014): the formula, its terms,
    # the commanded speed and the margin, as the table proofs model them.
    (ISO_SRC, r"const double v = (s \* p\.v_r);", [("p.v_r", "vr")], ISO_G, "v", ()),
    (ISO_SRC, r"t\.T_r = (p\.T_r \+ p\.sensing_latency);", [("p.T_r", "tr0"), ("p.sensing_latency", "lat")],
     ISO_G, "Tr", ()),
    (ISO_SRC, r"t\.S_r = (\(phi \* v_r\) \* t\.T_r);", [("phi", "phi"), ("v_r", "v"), ("t.T_r", "Tr")], ISO_G, "Sr",
     ("vd",)),
    (ISO_SRC, r"return \{(v / a), ", [], ("iso_table_decel.g",), "Ts", ()),
    (ISO_SRC, r"return \{v / a, (v \* v / \(2\.0 \* a\)), ", [("2.0", "2")], ("iso_table_decel.g",), "Ss", ()),
    (ISO_SRC, r"double sp_formula\([^)]*\) \{\s*return ([^;]*);", ISO_FORMULA + [("t.T_s", "Ts"), ("t.S_s", "Ss")],
     ("iso_table_decel.g",), "Sp", ()),
    (ISO_SRC, r"double sp_formula\([^)]*\) \{\s*return ([^;]*);", ISO_FORMULA + [("t.T_s", "ts"), ("t.S_s", "ss")],
     ("iso_table_given.g",), "Sp", ()),
    (ISO_SRC, r"table\[k\] = (sp \+ kIsoTableMargin);", [("sp", "y"), ("kIsoTableMargin", "m")],
     ("iso_table_margin.g",), "e", ()),
]
# The kernel constants whose values proofs/coq/Directed.v writes as numbers
# (its ranges are tied as text by NEEDLES).
COQ_CONSTANTS = [("SSM_MIN_ROBOT_SPEED_M_S", 1.0 / 1024), ("SSM_MAX_ROBOT_SPEED_M_S", 10.0),
                 ("SSM_MAX_VELOCITY_M_S", 100.0), ("SSM_MAX_COORD_M", 100.0)]
# Comparisons and data flow the proofs assume, verbatim.
NEEDLES = [
    ("kernel/src/monitor.cpp", "bool s = d2 <= inflate_sq(td);"),
    ("kernel/src/monitor.cpp", "bool rd = d2 <= inflate_sq(tr);"),
    ("kernel/src/monitor.cpp", "s = s && a2 <= inflate_sq(ta);"),
    ("kernel/src/monitor.cpp", "rd = rd && a2 <= inflate_sq(tra);"),
    ("kernel/src/monitor.cpp", "stop = stop || s;"),
    ("kernel/src/monitor.cpp", "red = red || rd;"),
    ("kernel/src/monitor.cpp", "const double a2 = dist2_alt(h, i, rx, ry, rz);"),
    ("kernel/src/monitor.cpp", "const double a2 = dist2_alt(h, i, r.x[j], r.y[j], r.z[j]);"),
    ("kernel/src/monitor.cpp", "return dist2_of(h.x[i], h.y[i], h.z[i], rx, ry, rz);"),
    ("kernel/src/monitor.cpp", "return dist2_of(h.ax[i], h.ay[i], h.az[i], rx, ry, rz);"),
    ("kernel/src/monitor.cpp", "stop |= d2 <= loadv(td2 + i);"),
    ("kernel/src/monitor.cpp", "red |= d2 <= loadv(tr2 + i);"),
    ("kernel/src/monitor.cpp", "stop_h |= d2 <= loadv(tdh2 + i);"),
    ("kernel/src/monitor.cpp", "red_h |= d2 <= loadv(trh2 + i);"),
    ("kernel/src/monitor.cpp", "mon->s_d2[j][i] = inflate_sq(td);"),
    ("kernel/src/monitor.cpp", "mon->s_d_red2[j][i] = inflate_sq(tr);"),
    ("kernel/src/monitor.cpp", "const double hys = m.cfg.hysteresis_m;"),
    ("kernel/src/monitor.cpp", "const double hys = c.hysteresis_m;"),
    ("kernel/src/monitor.cpp", "const double d2 = dist2(h, i, r.x[j], r.y[j], r.z[j]);"),
    ("kernel/src/monitor.cpp", "if (in) {"),
    ("kernel/src/monitor.cpp", "if (all_clear(m, r, human, mid, hys)) {"),
    ("kernel/src/monitor.cpp", "const double sp = level_sp(m, r, h, i, j, k);"),
    # The robot's speed toward the person (REQ-KER-073): the expressions
    # proofs/coq/Directed.v models (direction_sound, velocity_check_sound),
    # verbatim: binary64, left to right, no contraction.
    ("kernel/src/monitor.cpp", "const double dx = hx - r.x[j];"),
    ("kernel/src/monitor.cpp", "const double dy = hy - r.y[j];"),
    ("kernel/src/monitor.cpp", "const double dz = hz - r.z[j];"),
    ("kernel/src/monitor.cpp", "const double d2 = dx * dx + dy * dy + dz * dz;"),
    ("kernel/src/monitor.cpp", "if (!(d2 >= 0x1p-40)) {"),
    ("kernel/src/monitor.cpp", "const double a = r.vx[j] * dx + r.vy[j] * dy + r.vz[j] * dz;"),
    ("kernel/src/monitor.cpp", "const double l = __builtin_sqrt(d2);"),
    ("kernel/src/monitor.cpp", "if (a <= m.dir_w[q] * l) {"),
    ("kernel/src/monitor.cpp", "const double phi_k = static_cast<double>(q) * 0.125 - 0x1p-20;"),
    ("kernel/src/monitor.cpp", "mon->dir_w[q] = c.speed_v_r_m_s * phi_k;"),
    ("kernel/src/monitor.cpp", "mon->dir_v2 = (vr * vr) * (1.0 - 0x1p-20);"),
    ("kernel/src/monitor.cpp", "const double v2 = vx * vx + vy * vy + vz * vz;"),
    ("kernel/src/monitor.cpp", "if (m.cfg.directed_speed == 1u && !(v2 <= m.dir_v2)) {"),
    ("kernel/src/monitor.cpp", "if (r.has_v == 0u || h.own[i] == 0u) {"),
    ("kernel/src/config.cpp", "if (!c.failed && cfg->speed_v_r_m_s < SSM_MIN_ROBOT_SPEED_M_S) {"),
    # The exact passes' filter (REQ-KER-008): the expressions proofs/coq/Filter.v
    # models (filter_sound, filter_sound_present), verbatim, and its ranges.
    ("kernel/src/monitor.cpp", "constexpr double kSlack = 0x1p-20;"),
    ("kernel/src/monitor.cpp", "constexpr double kLeast = 0x1p-19;"),
    ("kernel/src/monitor.cpp", "inline bool may_beat(double d2, double bb) { return bb < kLeast || d2 < bb * bb; }"),
    ("kernel/src/monitor.cpp", "const double bb = ((m.s_d_m[j][i] + h.ext[i]) + t.margin) + kSlack;"),
    ("kernel/src/monitor.cpp", "if (!may_beat(d2, bb)) {"),
    ("kernel/src/monitor.cpp", "double d = __builtin_sqrt(d2) - h.ext[i];"),
    ("kernel/src/monitor.cpp", "const double ab = ((m.s_d_m[j][i] + h.aext[i]) + t.margin) + kSlack;"),
    ("kernel/src/monitor.cpp", "if (!may_beat(a2, ab)) {"),
    ("kernel/src/monitor.cpp", "const double da = __builtin_sqrt(a2) - h.aext[i];"),
    ("kernel/src/monitor.cpp", "consider(t, d - m.s_d_m[j][i], d, p, i, j, reach);"),
    ("kernel/src/monitor.cpp", "const vd bb = (s + t.margin) + kSlack;"),
    ("kernel/src/monitor.cpp", "const bool small = !(t.margin + kSlack >= kLeast);"),
    ("kernel/src/monitor.cpp", "const uint32_t bits = small ? kAllLanes : lane_bits(d2 < bb * bb);  // may_beat"),
    ("kernel/src/monitor.cpp", "const vd margin = d - s;"),
    ("kernel/src/monitor.cpp", "const double bound = (m.s_d_max_m[j] + e.best.margin) + kSlack;"),
    ("kernel/src/monitor.cpp", "const double b2 = bound < kLeast ? kFar * kFar : bound * bound;"),
    ("proofs/coq/Filter.v", "0 <= S <= Sx -> Sx <= 64 -> 0 <= ext <= 256 -> -512 <= t <= 2097152 ->"),
    ("proofs/coq/Filter.v", "Definition slack : R := / 1048576."),
    ("proofs/coq/Filter.v", "Definition least : R := / 524288."),
    # The ranges Directed.v assumes, as Coq text, against ssm.h's constants.
    ("proofs/coq/Directed.v", "/ 1024 <= vr <= 10 -> 0 <= phi <= 1 ->"),
    ("proofs/coq/Directed.v", "Rabs vx <= 100 -> Rabs vy <= 100 -> Rabs vz <= 100 ->"),
    ("proofs/coq/Directed.v", "Rabs hx <= 100 -> Rabs hy <= 100 -> Rabs hz <= 100 ->"),
    # The table: the data chosen by a speed at least the real one, the human
    # speeds within the proofs' vh range, the ISO 13855 choice as IsoTable.v's.
    (ISO_SRC, "return from_table(p, v_sel);"),
    (ISO_SRC, "const double sp = terms(p, v, v_sel, v_sel <= v_red, phi).S_p;"),
    (ISO_SRC, "require(phi >= 0.0 && phi <= 1.0, \"directed speed: phi must be in [0, 1]\");"),
    (ISO_SRC, "const double s2 = total(2.0);"),
    (ISO_SRC, "const double s16 = total(1.6);"),
    (ISO_SRC, "if (s2 <= 0.5) {"),
    (ISO_SRC, "if (s16 >= 0.5) {"),
    (ISO_SRC, "t.S_p = 0.5;"),
    (ISO_SRC, "at_most(p.v_h.value_or(0.0), kIsoMaxSpeed, \"v_h\", \"m/s\");"),
]


def tokens(text):
    out = []
    for m in re.finditer(r"\s*([A-Za-z_][A-Za-z_0-9]*|0x[0-9a-fA-Fp\-.]+|[0-9.]+(?:[eE][+-]?[0-9]+)?|[-+*/(),])", text):
        out.append(m.group(1))
    if "".join(out) != re.sub(r"\s+", "", text):
        raise ValueError(f"cannot tokenise `{text}`")
    return out


def parse(text):
    """+ - * / with C precedence, left-associative; rnd(e) kept as ('rnd', e)."""
    toks = tokens(text)
    pos = [0]

    def peek():
        return toks[pos[0]] if pos[0] < len(toks) else None

    def take(t=None):
        tok = peek()
        if t is not None and tok != t:
            raise ValueError(f"expected `{t}` in `{text}`, got `{tok}`")
        pos[0] += 1
        return tok

    def atom():
        tok = take()
        if tok == "(":
            e = expr()
            take(")")
            return e
        if tok == "rnd" and peek() == "(":
            take("(")
            e = expr()
            take(")")
            return ("rnd", e)
        if tok is None or not re.match(r"[A-Za-z_0-9]", tok):
            raise ValueError(f"unexpected `{tok}` in `{text}`")
        return tok

    def term():
        e = atom()
        while peek() in ("*", "/"):
            op = take()
            e = (op, e, atom())
        return e

    def expr():
        e = term()
        while peek() in ("+", "-"):
            op = take()
            e = (op, e, term())
        return e

    e = expr()
    if peek() is not None:
        raise ValueError(f"trailing `{peek()}` in `{text}`")
    return e


def strip_rnd(e, name, where):
    """The Gappa expression without rnd(); every operation must be rounded
    (the kernel rounds every binary64 operation)."""
    if isinstance(e, str):
        return e
    if e[0] == "rnd":
        inner = e[1]
        if isinstance(inner, str) or inner[0] == "rnd":
            problems.append(f"{where}: `{name}` rounds something that is not an operation")
            return strip_rnd(inner, name, where)
        return (inner[0], strip_rnd(inner[1], name, where), strip_rnd(inner[2], name, where))
    problems.append(f"{where}: `{name}` has an unrounded `{e[0]}` (the kernel rounds every operation)")
    return (e[0], strip_rnd(e[1], name, where), strip_rnd(e[2], name, where))


def inline(e, defs, names):
    if isinstance(e, str):
        return inline(defs[e], defs, names) if e in names else e
    if e[0] == "rnd":
        return ("rnd", inline(e[1], defs, names))
    return (e[0], inline(e[1], defs, names), inline(e[2], defs, names))


def show(e):
    if isinstance(e, str):
        return e
    if e[0] == "rnd":
        return f"rnd({show(e[1])})"
    return f"({show(e[1])} {e[0]} {show(e[2])})"


def read_gappa(path):
    """Definitions, range hypotheses [(subject, lo, hi)], @FIX subjects, and
    the free variables of a Gappa file."""
    text = re.sub(r"#[^\n]*", "", open(path).read())
    defs = {}
    for m in re.finditer(r"^\s*([A-Za-z_]\w*)\s*=\s*([^;]*);", text, flags=re.M):
        defs[m.group(1)] = m.group(2).strip()
    goal = re.search(r"\{(.*?)->", text, flags=re.S)
    hyp = goal.group(1) if goal else ""
    ranges = [(m.group(1).strip(), m.group(2), m.group(3)) for m in
              re.finditer(r"(?:^|/\\)\s*([^/{}]*?)\s+in\s+\[\s*([^,\]]+)\s*,\s*([^\]]+)\]", hyp)]
    fixes = re.findall(r"@FIX\((\w+)\s*,", hyp)
    used = set()
    for expr in list(defs.values()) + [r[0] for r in ranges]:
        expr = re.sub(r"0x[0-9a-fA-F.]+p[-+]?[0-9]+", " ", expr)
        used |= {t for t in re.findall(r"[A-Za-z_]\w*", expr) if t != "rnd"}
    free = sorted(used - set(defs))
    return defs, ranges, fixes, free


def num(text):
    text = text.strip()
    neg = text.startswith("-")
    body = text[1:] if neg else text
    v = float.fromhex(body) if body.lower().startswith("0x") else float(body)
    return -v if neg else v


def check_ranges(name, defs, ranges, c, res):
    """Each range hypothesis of one .g file: one per name, on an input (not a definition), equal to
    (or containing) the kernel constant's range it models. Returns the names given a range."""
    seen = {}
    for subject, lo, hi in ranges:
        if subject in seen:
            problems.append(f"gappa {name}: `{subject}` has more than one range hypothesis "
                            f"([{seen[subject][0]}, {seen[subject][1]}] and [{lo}, {hi}]): one name, one meaning")
            continue
        seen[subject] = (lo, hi)
        if subject in defs:
            problems.append(f"gappa {name}: `{subject}` is both defined and given a range")
        want = RANGES[name].get(subject)
        if want is None:
            problems.append(f"gappa {name}: range hypothesis on `{subject}` models no kernel constant")
            continue
        kind, fn = want
        klo, khi = fn(c)
        plo, phi = num(lo), num(hi)
        res["ranges_checked"] += 1
        ok = (plo == klo and phi == khi) if kind == "exact" else (plo <= klo and phi >= khi)
        if not ok:
            rel = "equal" if kind == "exact" else "contain"
            problems.append(f"gappa {name}: `{subject} in [{lo}, {hi}]` does not {rel} the kernel's "
                            f"[{klo!r}, {khi!r}]")
    return seen


def check_hypotheses(name, defs, seen, fixes, free, c, res):
    """Every tied input has its range, every free variable is covered, one @FIX per name, and the
    proof's constants equal the kernel's."""
    for subject in RANGES[name]:
        if subject not in seen:
            problems.append(f"gappa {name}: no range hypothesis for `{subject}`")
    covered = set()
    for subject in seen:
        covered |= set(re.findall(r"[A-Za-z_]\w*", subject))
    for v in free:
        if v not in covered:
            problems.append(f"gappa {name}: free variable `{v}` has no range hypothesis")
    for v in sorted(set(fixes)):
        if fixes.count(v) > 1:
            problems.append(f"gappa {name}: `{v}` has more than one @FIX hypothesis")
    for const, kname in CONSTANTS.items():
        if const in defs:
            res["constants_checked"] += 1
            if num(re.sub(r"^rnd\((.*)\)$", r"\1", defs[const])) != c[kname]:
                problems.append(f"gappa {name}: constant {const} = {defs[const]} != kernel {kname} = {c[kname]!r}")


def check_ties(root, parsed, sources, res):
    """The proofs' expressions against the kernel source's, after the name
    mapping: every place the pattern matches (the same expression written in
    two passes is tied twice)."""
    for kfile, pattern, mapping, gfiles, gname, inl in TIES:
        src = sources.setdefault(kfile, open(os.path.join(root, kfile)).read())
        found = list(re.finditer(pattern, src))
        if not found:
            problems.append(f"kernel no longer computes as the proof models: no match for /{pattern}/ in {kfile}")
        for m in found:
            tie_one(m.group(1), kfile, mapping, gfiles, gname, inl, parsed, res)


def tie_one(ctext, kfile, mapping, gfiles, gname, inl, parsed, res):
    """One kernel expression against its definition in each Gappa file."""
    for k, v in sorted(mapping, key=lambda kv: -len(kv[0])):
        ctext = ctext.replace(k, "\x00" + v + "\x00")
    ctext = ctext.replace("\x00", " ")
    try:
        kexpr = parse(ctext)
    except ValueError as e:
        problems.append(f"{kfile}: cannot read the kernel expression for `{gname}`: {e}")
        return
    for gfile in gfiles:
        defs = parsed.get(gfile)
        if defs is None or gname not in defs:
            problems.append(f"gappa {gfile}: no definition of `{gname}` (tied to {kfile})")
            continue
        res["expressions_checked"] += 1
        try:
            gexpr = inline(parse(defs[gname]), {k: parse(v) for k, v in defs.items()}, inl)
        except ValueError as e:
            problems.append(f"gappa {gfile}: cannot read `{gname}`: {e}")
            continue
        gplain = strip_rnd(gexpr, gname, f"gappa {gfile}")
        if gplain != kexpr:
            problems.append(f"expression `{gname}`: proof {gfile} computes {show(gplain)}, "
                            f"kernel {kfile} computes {show(kexpr)}")


def check_static(root):
    """Range hypotheses against the kernel's constants and the proofs'
    expressions against the kernel's source, without running any prover."""
    res = {"ranges_checked": 0, "expressions_checked": 0, "constants_checked": 0, "needles_checked": 0}
    c = header_constants(root)
    gdir = os.path.join(root, "proofs/gappa")
    files = sorted(n for n in os.listdir(gdir) if n.endswith(".g"))
    parsed = {}
    for name in files:
        if name not in RANGES:
            problems.append(f"gappa {name}: no range table in check_proofs.py (every input range must be tied)")
            continue
        defs, ranges, fixes, free = read_gappa(os.path.join(gdir, name))
        parsed[name] = defs
        seen = check_ranges(name, defs, ranges, c, res)
        check_hypotheses(name, defs, seen, fixes, free, c, res)
    sources = {}
    check_ties(root, parsed, sources, res)
    for kfile, needle in NEEDLES:
        src = sources.setdefault(kfile, open(os.path.join(root, kfile)).read())
        res["needles_checked"] += 1
        if needle not in src:
            problems.append(f"kernel no longer computes as the proof models: missing `{needle}` in {kfile}")
    for name, value in COQ_CONSTANTS:
        res["constants_checked"] += 1
        if c.get(name) != value:
            problems.append(f"proofs/coq/Directed.v assumes {name} = {value}, ssm.h has {c.get(name)}")
    return res


def check_margin(work):
    """A smaller margin must not be provable (the margin is needed)."""
    g = open(os.path.join(ROOT, "proofs/gappa/decision.g")).read()
    mutant = os.path.join(work, "decision_small_margin.g")
    open(mutant, "w").write(g.replace("M = 0x1p-30;", "M = 0x1p-36;"))
    r = run(["gappa", mutant])
    if r.returncode == 0:
        problems.append("gappa: decision.g is still proved with a margin of 2^-36 (the proof does not depend on M)")
    return {"mutants": 1, "mutants_killed": 0 if r.returncode == 0 else 1}


def check_filter_slack(work):
    """Filter.v with a slack of 2^-40 must not be accepted (the slack is
    needed: it must exceed the rounding errors). Runs after check_coq, which
    leaves Directed.vo in work."""
    v = open(os.path.join(ROOT, "proofs/coq/Filter.v")).read()
    mutant = v.replace("/ 1048576", "/ 1099511627776")
    if mutant == v:
        problems.append("coq Filter.v: no slack of / 1048576 to plant a smaller one")
        return {"mutants": 1, "mutants_killed": 0}
    open(os.path.join(work, "FilterSmallSlack.v"), "w").write(mutant)
    r = run(["coqc", "-R", ".", "SSM", "FilterSmallSlack.v"], cwd=work)
    if r.returncode == 0:
        problems.append("coq: Filter.v is still proved with a slack of 2^-40 (the proof does not depend on it)")
    return {"mutants": 1, "mutants_killed": 0 if r.returncode == 0 else 1}


# Planted faults that the static checks must refuse (--self-test): (name,
# file, old, new, a word the refusal must contain).
STATIC_MUTANTS = [
    ("one name for two quantities (the hy bug)", "proofs/gappa/decision.g", "hys", "hy", "more than one range"),
    ("range narrower than the kernel's", "proofs/gappa/decision.g", "hs in [0, 10]", "hs in [0, 5]", "does not equal"),
    ("kernel range widened", "kernel/include/ssm/ssm.h", "#define SSM_MAX_OFFSET_M 10.0", "#define SSM_MAX_OFFSET_M 20.0",
     "does not equal"),
    ("path rounding bound too small", "proofs/gappa/decision.g", "L - ext in [-0x1p-41, 0x1p-41]",
     "L - ext in [-0x1p-50, 0x1p-50]", "does not contain"),
    ("range hypothesis dropped", "proofs/gappa/squared_threshold.g", "sp in [0, 10] /\\ ", "", "no range hypothesis"),
    ("proof sums in another order", "proofs/gappa/decision.g", "sg = rnd(rnd(rnd(hs + sp) + rs) + ex);",
     "sg = rnd(rnd(hs + rnd(sp + rs)) + ex);", "computes"),
    ("kernel sums in another order", "kernel/src/internal.hpp", "return ((c.h_s_m[i] + c.s_p_m) + c.r_s_m[j]) + extra;",
     "return (c.h_s_m[i] + (c.s_p_m + c.r_s_m[j])) + extra;", "computes"),
    ("kernel adds hysteresis to S_d_red instead of td", "kernel/src/monitor.cpp",
     "bool sh = d2 <= inflate_sq(td + hys);", "bool sh = d2 <= inflate_sq(tr + hys);",
     "no longer computes"),
    ("proof leaves an operation unrounded", "proofs/gappa/squared_threshold.g", "td = rnd(sd + ext);", "td = sd + ext;",
     "unrounded"),
    ("proof margin differs from the kernel", "proofs/gappa/squared_threshold.g", "M = 0x1p-30;", "M = 0x1p-29;",
     "constant M"),
    ("vector loop drops the z term", "kernel/src/monitor.cpp", "const vd d2 = dx * dx + dy * dy + dz * dz;",
     "const vd d2 = dx * dx + dy * dy;", "computes"),
    ("speed table sums in another order", "adapters/config/src/iso15066.cpp",
     "return v_h * (t.T_r + t.T_s) + t.S_r + t.S_s + t.C + t.Z_d + t.Z_r;",
     "return v_h * (t.T_r + t.T_s) + (t.S_r + t.S_s) + t.C + t.Z_d + t.Z_r;", "expression `Sp`"),
    ("speed table chooses stopping data by the rounded speed", "adapters/config/src/iso15066.cpp",
     "return from_table(p, v_sel);", "return from_table(p, v);", "no longer computes"),
    ("speed table range wider than its proof", "adapters/config/include/ssm/config/iso15066.hpp",
     "kIsoMaxSpeed = 10.0;", "kIsoMaxSpeed = 20.0;", "does not equal"),
    ("speed table margin differs from the proof's", "adapters/config/include/ssm/config/iso15066.hpp",
     "kIsoTableMargin = 1e-9;", "kIsoTableMargin = 1e-10;", "constant m"),
    ("directed column test without its slack", "kernel/src/monitor.cpp",
     "const double phi_k = static_cast<double>(q) * 0.125 - 0x1p-20;",
     "const double phi_k = static_cast<double>(q) * 0.125;", "no longer computes"),
    ("directed speed range wider than its proof", "kernel/include/ssm/ssm.h",
     "#define SSM_MAX_ROBOT_SPEED_M_S 10.0", "#define SSM_MAX_ROBOT_SPEED_M_S 20.0", "Directed.v assumes"),
]


def self_test():
    """Every planted mutant must make check_static refuse, with the expected
    kind of message; the unmutated tree must pass."""
    global problems
    failures = []
    problems = []
    check_static(ROOT)
    if problems:
        failures.append(f"unmutated tree refused: {problems}")
    for name, rel, old, new, word in STATIC_MUTANTS:
        tmp = tempfile.mkdtemp(prefix="ssm_proof_mutant_")
        for sub in ("proofs/gappa", "proofs/coq", "kernel/src", "kernel/include/ssm", "adapters/config/src",
                    "adapters/config/include/ssm/config"):
            shutil.copytree(os.path.join(ROOT, sub), os.path.join(tmp, sub))
        path = os.path.join(tmp, rel)
        text = open(path).read()
        if old not in text:
            failures.append(f"mutant '{name}': `{old}` not found in {rel}")
            continue
        open(path, "w").write(text.replace(old, new))
        problems = []
        check_static(tmp)
        hit = [p for p in problems if word in p]
        print(f"proofs self-test: mutant '{name}': " + (f"refused: {hit[0]}" if hit else "NOT refused"))
        if not hit:
            failures.append(f"mutant '{name}' not refused (got {problems})")
        shutil.rmtree(tmp)
    for f in failures:
        print("proofs self-test: FAIL:", f)
    n = len(STATIC_MUTANTS)
    print(f"proofs self-test: {n + 1 - len(failures)} passed, {len(failures)} failed")
    return 1 if failures else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--update", action="store_true", help="rewrite proofs/results.json")
    ap.add_argument("--work", help="scratch directory (default: a temporary one)")
    ap.add_argument("--json", help="write this run's results and problems here (the evidence bundle)")
    ap.add_argument("--self-test", action="store_true",
                    help="plant each static mutant and require the checker to refuse it (no prover runs)")
    a = ap.parse_args()
    if a.self_test:
        return self_test()
    work = a.work or tempfile.mkdtemp(prefix="ssm_proofs_")
    os.makedirs(work, exist_ok=True)
    results = {}
    for tool, fn in (("static", lambda w: check_static(ROOT)), ("gappa", check_gappa), ("margin", check_margin),
                     ("coq", check_coq), ("filter", check_filter_slack), ("spin", check_spin)):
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
    if a.json:
        with open(a.json + ".tmp", "w") as f:
            json.dump({"results": results, "problems": problems}, f, indent=1, sort_keys=True)
        os.replace(a.json + ".tmp", a.json)
    for p in problems:
        print("proofs: FAIL:", p)
    n_ok = sum(r.get("proved", 0) for r in results.values())
    n_all = sum(r.get("total", 0) for r in results.values())
    print(f"proofs: {n_ok} of {n_all} proved; {n_ok} passed, {len(problems)} failed")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
