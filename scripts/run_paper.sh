#!/usr/bin/env bash
# The main job: the paper's scenarios A, B and C end to end on bundled data.
# Builds the `ssm` command, prints the separation matrices (Tables II-IV),
# generates the simulated RGB-D sessions with a fixed seed (ssm simulate:
# "wrist" for A, "head" for B and C), and replays each through the whole
# pipeline (OpenPose JSON + depth -> 3D -> robot frame, joints -> kernel FK,
# kernel, simulated Nao closing the loop), writing decisions, summaries, the
# plots of Figs. 3-5 and the overlay of Fig. 1 under out/paper/ (or $1).
# Then the paper's future work, an industrial scenario: the UR5 cell of
# examples/urdf/ur5_cell.json, its arm sweeping in closed loop, a person
# walking up to the workbench ("workbench"), replayed the same way.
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
echo "== simulated sessions (seed 1): wrist approach (A), wrist then head (B, C), the UR5 workbench"
"$ssm" simulate --script wrist --seed 1 --out "$work/session_wrist" 2> "$work/sim_wrist.log" &
pid=$!
"$ssm" simulate --script head --seed 1 --out "$work/session_head" 2> "$work/sim_head.log"
wait "$pid"
"$ssm" simulate --script workbench --cell examples/urdf/ur5_cell.json --seed 1 --out "$work/session_workbench" \
  2> "$work/sim_workbench.log"
tail -n 1 "$work/sim_wrist.log" "$work/sim_head.log" "$work/sim_workbench.log" | grep -v '^$'
# One scenario: its matrices (markdown and JSON), the thresholds of the nose and
# the right wrist to ROBOT_KEYPOINT, and the replay into $work/NAME.
scenario() {
  local name=$1 cfg=$2 session=$3 rk=$4
  "$ssm" matrix "$cfg" --format markdown > "$work/matrix_$name.md"
  "$ssm" matrix "$cfg" --format json > "$work/matrix_$name.json"
  python3 - "$work/matrix_$name.json" "$rk" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
h, r = j["human"], j["robot"]
e = r.index(sys.argv[2])
for name in ("nose", "r_wrist"):
    i = h.index(name)
    print(f"  {sys.argv[2]} / {name:<7}  S_d = {j['S_d'][i][e]:.2f} m   S_d_red = {j['S_d_red'][i][e]:.2f} m")
PY
  "$ssm" replay "$session" --config "$cfg" --out "$work/$name" 2> "$work/replay_$name.log" | sed 's/^/  /'
  mv "$work/matrix_$name.md" "$work/$name/matrix.md"
  mv "$work/matrix_$name.json" "$work/$name/matrix.json"
}
cfg_name() { python3 -c "import json,sys;print(json.load(open(sys.argv[1]))['name'])" "$1"; }
for s in a b c; do
  cfg=examples/paper/scenario_$s.json
  session=$work/session_head
  [ "$s" = a ] && session=$work/session_wrist
  echo
  echo "== scenario ${s^^}: $(cfg_name "$cfg")"
  scenario "scenario_$s" "$cfg" "$session" end_effector
done
echo
cfg=examples/urdf/ur5_cell.json
echo "== industrial: $(cfg_name "$cfg"), a person walking up to the workbench"
scenario industrial_workbench "$cfg" "$work/session_workbench" tool
# Nothing half-written: results replace the old ones only when all are complete.
rm -rf "$out/industrial_workbench"
mv "$work/industrial_workbench" "$out/industrial_workbench"
for s in a b c; do
  rm -rf "$out/scenario_$s"
  mv "$work/scenario_$s" "$out/scenario_$s"
done
rm -rf "$out/sessions"
mkdir -p "$out/sessions"
mv "$work/session_wrist" "$out/sessions/wrist"
mv "$work/session_head" "$out/sessions/head"
mv "$work/session_workbench" "$out/sessions/workbench"
echo
echo "Plots, overlays, decisions and summaries: $out/scenario_{a,b,c}/ and $out/industrial_workbench/ (index.html,"
echo "distance_*.svg, overlay.png, decisions.jsonl, summary.json, matrix.md); the simulated sessions:"
echo "$out/sessions/{wrist,head,workbench}/"
