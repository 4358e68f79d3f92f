#!/usr/bin/env python3
"""Summary of a decision stream (`ssm monitor` / `ssm replay` output): time in
each mode, first REDUCED and STOP times, the worst margin and its pair, faults,
and the mode changes. Implements: REQ-CLI-002 (reporting)
Usage: summarize_decisions.py DECISIONS.jsonl [--json OUT]"""
import argparse
import json
import sys


def summarize(lines):
    ds = [json.loads(l) for l in lines if l.strip()]
    if not ds:
        raise SystemExit("summarize: no decisions")
    time_in = {"STOP": 0.0, "REDUCED": 0.0, "NORMAL": 0.0}
    first = {}
    changes = []
    worst = None
    faults = {}
    prev = None
    for k, d in enumerate(ds):
        m = d["mode"]
        if k + 1 < len(ds) and d["t"] is not None and ds[k + 1]["t"] is not None:
            time_in[m] += max(0.0, ds[k + 1]["t"] - d["t"])
        if m not in first and m != "NORMAL":
            first[m] = d["t"]
        if m != prev:
            p = d.get("pair") or {}
            changes.append({"t": d["t"], "mode": m, "human": p.get("human"), "robot": p.get("robot"),
                            "distance": d.get("distance"), "threshold": d.get("threshold")})
            prev = m
        if d.get("margin") is not None and (worst is None or d["margin"] < worst["margin"]):
            worst = {"t": d["t"], "margin": d["margin"], "pair": d.get("pair")}
        for f in d.get("faults", []):
            faults[f] = faults.get(f, 0) + 1
    return {"decisions": len(ds), "config_hash": ds[0].get("config_hash"), "time_in_mode_s": time_in,
            "first_reduced_t": first.get("REDUCED"), "first_stop_t": first.get("STOP"),
            "worst_margin": worst, "faults": faults, "mode_changes": changes}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("decisions")
    ap.add_argument("--json")
    a = ap.parse_args()
    s = summarize(open(a.decisions).readlines())
    if a.json:
        with open(a.json, "w") as f:
            json.dump(s, f, indent=1, sort_keys=True)
            f.write("\n")
    t = s["time_in_mode_s"]
    print(f"  {s['decisions']} decisions; NORMAL {t['NORMAL']:.1f} s, REDUCED {t['REDUCED']:.1f} s, "
          f"STOP {t['STOP']:.1f} s; first REDUCED at t={s['first_reduced_t']}, first STOP at t={s['first_stop_t']}")
    for c in s["mode_changes"]:
        pair = f"{c['human']}/{c['robot']}" if c["human"] else "-"
        dist = f" d={c['distance']:.3f} m, threshold {c['threshold']:.3f} m" if c["distance"] is not None else ""
        print(f"    t={c['t']:5.1f} s  {c['mode']:<8} {pair}{dist}")
    if s["faults"]:
        print(f"  faults: {s['faults']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
