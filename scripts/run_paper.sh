#!/usr/bin/env bash
# The main job: the paper's scenarios A, B and C end to end on bundled data.
# Builds the `ssm` command, prints the separation matrices (Tables II-IV),
# generates the simulated RGB-D sessions with a fixed seed (ssm simulate:
# "wrist" for A, "head" for B and C), and replays each through the whole
# pipeline (OpenPose JSON + depth -> 3D -> robot frame, joints -> kernel FK,
# kernel, simulated Nao closing the loop), writing decisions, summaries, the
# plots of Figs. 3-5 and the overlay of Fig. 1 under out/paper/ (or $1).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
out=${1:-out/paper}
scripts/setup.sh core
echo "== building (release)"
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release -DSSM_BUILD_TESTS=OFF -DSSM_BUILD_BENCH=OFF >/dev/null
cmake --build build/release -j"$(nproc)" --target ssm
ssm=$here/build/release/apps/ssm/ssm
mkdir -p "$out"
work=$(mktemp -d "$out/.work.XXXXXX")
trap 'rm -rf "$work"' EXIT
echo
echo "== simulated sessions (seed 1): wrist approach (A), wrist then head (B, C)"
"$ssm" simulate --script wrist --seed 1 --out "$work/session_wrist" 2> "$work/sim_wrist.log" &
pid=$!
"$ssm" simulate --script head --seed 1 --out "$work/session_head" 2> "$work/sim_head.log"
wait "$pid"
tail -n 1 "$work/sim_wrist.log" "$work/sim_head.log" | grep -v '^$'
for s in a b c; do
  cfg=examples/paper/scenario_$s.json
  session=$work/session_head
  [ "$s" = a ] && session=$work/session_wrist
  echo
  echo "== scenario ${s^^}: $(python3 -c "import json;print(json.load(open('$cfg'))['name'])")"
  "$ssm" matrix "$cfg" --format markdown > "$work/matrix_$s.md"
  "$ssm" matrix "$cfg" --format json > "$work/matrix_$s.json"
  python3 - "$work/matrix_$s.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
h, r = j["human"], j["robot"]
e = r.index("end_effector")
for name in ("nose", "r_wrist"):
    i = h.index(name)
    print(f"  end effector / {name:<7}  S_d = {j['S_d'][i][e]:.2f} m   S_d_red = {j['S_d_red'][i][e]:.2f} m")
PY
  "$ssm" replay "$session" --config "$cfg" --out "$work/scenario_$s" 2> "$work/replay_$s.log" | sed 's/^/  /'
  mv "$work/matrix_$s.md" "$work/matrix_$s.json" "$work/scenario_$s/"
done
# Nothing half-written: results replace the old ones only when all are complete.
for s in a b c; do
  rm -rf "$out/scenario_$s"
  mv "$work/scenario_$s" "$out/scenario_$s"
done
rm -rf "$out/sessions"
mkdir -p "$out/sessions"
mv "$work/session_wrist" "$out/sessions/wrist"
mv "$work/session_head" "$out/sessions/head"
echo
echo "Plots, overlays, decisions and summaries: $out/scenario_{a,b,c}/ (index.html, distance_*.svg, overlay.png,"
echo "decisions.jsonl, summary.json, matrix.md); the simulated sessions: $out/sessions/{wrist,head}/"
