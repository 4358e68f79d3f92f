#!/usr/bin/env bash
# Perception that fails like a real camera (REQ-SIM-008, REQ-SIM-009): the
# paper's scenarios A, B and C replayed on sessions from the default camera and
# from the paper's SR300, each without and with the `realistic` error models,
# and one table of what it cost and whether the ground truth still holds:
# time slowed, spurious and missed (summary.json `availability`), the
# ground-truth verdict, and the lift error per keypoint class (median and 95th
# percentile over the class's lifted keypoints). Writes out/perception/ (or $1):
# every session's replay folder and table.md.
# Usage: scripts/run_perception.sh [OUT]   (about 5 minutes on 2 cores)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
out=${1:-out/perception}
scripts/setup.sh core
echo "== building (release)"
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release -DSSM_BUILD_TESTS=OFF -DSSM_BUILD_BENCH=OFF >/dev/null
cmake --build build/release -j"$(nproc)" --target ssm
ssm=$here/build/release/apps/ssm/ssm
mkdir -p "$out"
work=$(mktemp -d "$out/.work.XXXXXX")
trap 'rm -rf "$work"' EXIT
variants=("d435:" "d435:realistic" "sr300:" "sr300:realistic")
for v in "${variants[@]}"; do
  cam=${v%%:*}
  err=${v#*:}
  name=$cam${err:+_$err}
  echo "== $name: simulating wrist and head (seed 1)"
  for script in wrist head; do
    "$ssm" simulate --script "$script" --seed 1 --camera "$cam" ${err:+--errors "$err"} --no-color \
      --out "$work/$name/session_$script" > /dev/null 2> "$work/$name.sim_$script.log"
  done
  # a_upper_body: the paper's own cell on the upper body only (REQ-PER-012), on scenario A's session
  for s in a b c a_upper_body; do
    session=$work/$name/session_head
    [ "${s:0:1}" = a ] && session=$work/$name/session_wrist
    if ! "$ssm" replay "$session" --config "examples/paper/scenario_$s.json" --out "$work/$name/scenario_$s" \
      > "$work/$name.replay_$s.out" 2> "$work/$name.replay_$s.log"; then
      # exit 1 is a ground-truth FAIL: reported in the table, never hidden
      [ -f "$work/$name/scenario_$s/summary.json" ] || { cat "$work/$name.replay_$s.log"; exit 2; }
    fi
    echo "   scenario $s: $(tail -n 1 "$work/$name.replay_$s.out")"
  done
  rm -rf "$work/$name/session_wrist" "$work/$name/session_head"
done
python3 - "$work" "${variants[@]}" > "$work/table.md" <<'PY'
import json, sys
work, variants = sys.argv[1], sys.argv[2:]
classes = {"head": ["nose", "neck", "r_eye", "l_eye", "r_ear", "l_ear"],
           "arms": ["r_shoulder", "r_elbow", "r_wrist", "l_shoulder", "l_elbow", "l_wrist"],
           "legs": ["r_hip", "r_knee", "r_ankle", "l_hip", "l_knee", "l_ankle"]}
def verdict(v):
    return "incomplete (a subset cell)" if v.startswith("incomplete: the cell does not monitor") else v


print("| session | scenario | slowed s | spurious s | missed s | ground truth | lift error p50 / p95 / max m (head; arms; legs) |")
print("|---|---|---|---|---|---|---|")
for v in variants:
    cam, err = v.split(":")
    name = cam + ("_" + err if err else "")
    for s in ("a", "b", "c", "a_upper_body"):
        j = json.load(open(f"{work}/{name}/scenario_{s}/summary.json"))
        a, g = j.get("availability", {}), j.get("ground_truth", {})
        per = g.get("lift_errors_per_keypoint")
        cells = [] if per is not None else ["not reported (no ground-truth check for this cell)"]
        per = per or {}
        for c, names in (classes.items() if cells == [] else ()):
            rows = [per[n] for n in names if n in per]
            if not rows:
                cells.append("none lifted")
                continue
            # The class's figures: the largest of its keypoints' medians and 95th percentiles.
            cells.append("%.3f / %.3f / %.2f" % (max(r["p50_error_m"] for r in rows), max(r["p95_error_m"] for r in rows),
                                                 max(r["max_error_m"] for r in rows)))
        # Subset cells have no availability (the check needs every keypoint): the time below full speed instead.
        t = j.get("time_in_mode_s", {})
        slowed = a.get("slowed_s", t.get("REDUCED", 0) + t.get("STOP", 0))
        f = lambda k: "%.2f" % a[k] if k in a else "-"
        print(f"| {name} | {s.upper().replace('_', ' ')} | {slowed:.2f} | {f('spurious_s')} | {f('missed_s')} | "
              f"{verdict(g.get('verdict', '-'))} | "
              + "; ".join(cells) + " |")
PY
for v in "${variants[@]}"; do
  cam=${v%%:*}; err=${v#*:}; name=$cam${err:+_$err}
  rm -rf "$out/$name"
  mv "$work/$name" "$out/$name"
done
mv "$work/table.md" "$out/table.md"
echo
cat "$out/table.md"
echo
echo "Replays: $out/{d435,d435_realistic,sr300,sr300_realistic}/scenario_{a,b,c,a_upper_body}/; the table: $out/table.md"
