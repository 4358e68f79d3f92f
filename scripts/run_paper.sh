#!/usr/bin/env bash
# The main job: the paper's scenarios A, B and C end to end on bundled data.
# Builds the `ssm` command, prints the separation matrices (Tables II-IV) and
# runs the kernel on the scripted approaches of examples/paper/, writing the
# decision logs and summaries under out/paper/ (or $1).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
out=${1:-out/paper}
scripts/setup.sh core
echo "== building (release)"
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release -DSSM_BUILD_TESTS=OFF -DSSM_BUILD_BENCH=OFF >/dev/null
cmake --build build/release -j"$(nproc)" --target ssm
ssm=build/release/apps/ssm/ssm
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for s in a b c; do
  cfg=examples/paper/scenario_$s.json
  echo
  echo "== scenario ${s^^}: $(python3 -c "import json;print(json.load(open('$cfg'))['name'])")"
  "$ssm" matrix "$cfg" --format markdown > "$tmp/matrix.md"
  "$ssm" matrix "$cfg" --format json > "$tmp/matrix.json"
  python3 - "$tmp/matrix.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
h, r = j["human"], j["robot"]
e = r.index("end_effector")
for name in ("nose", "r_wrist"):
    i = h.index(name)
    print(f"  end effector / {name:<7}  S_d = {j['S_d'][i][e]:.2f} m   S_d_red = {j['S_d_red'][i][e]:.2f} m")
PY
  "$ssm" monitor "$cfg" examples/paper/approach_$s.jsonl > "$tmp/decisions.jsonl"
  python3 tools/summarize_decisions.py "$tmp/decisions.jsonl" --json "$tmp/summary.json"
  # Nothing half-written: results appear only when complete.
  mkdir -p "$out/scenario_$s"
  mv "$tmp/matrix.md" "$tmp/matrix.json" "$tmp/decisions.jsonl" "$tmp/summary.json" "$out/scenario_$s/"
done
echo
echo "Logs and summaries: $out/scenario_{a,b,c}/ (matrix.md, matrix.json, decisions.jsonl, summary.json)"
