#!/usr/bin/env bash
# The online pipeline on one host (spec/channel.md): `ssm monitor --listen`,
# `ssm robot` and `ssm perceive --source sim` as three processes joined by the
# safety channel (UDP on 127.0.0.1; the frames and the joint values on ports of
# their own at the monitor), for the measured figures in README.md.
#   scripts/run_online.sh SSM CELL SCRIPT LOOPS OUT
# Runs SCRIPT (wrist, head, ...) LOOPS times at 30 fps, then writes into OUT:
# monitor.jsonl (every decision line), robot.jsonl (applied speed changes),
# robot_stats.json (latency p50/p99/max: capture to applied), perceive.json,
# and each process's standard error. Ctrl-C stops all three, the robot last.
# Exits 1, naming it, when one of the three did not end with 0.
set -euo pipefail
ssm=$1 cell=$2 script=$3 loops=$4 out=$5
mkdir -p "$out"
base=$(( 40000 + RANDOM % 20000 ))
mon="udp:127.0.0.1:$base" rob="udp:127.0.0.1:$(( base + 1 ))" joints="udp:127.0.0.1:$(( base + 2 ))"
"$ssm" monitor "$cell" --listen "$mon" --listen-joints "$joints" --decisions-to "$rob" >"$out/monitor.jsonl" 2>"$out/monitor.err" &
mpid=$!
"$ssm" robot "$cell" --listen "$rob" --monitor "$joints" --stats "$out/robot_stats.json" >"$out/robot.jsonl" 2>"$out/robot.err" &
rpid=$!
stop() { kill -INT "$mpid" 2>/dev/null || true; sleep 0.3; kill -INT "$rpid" 2>/dev/null || true; }
trap stop INT TERM
sleep 0.5
prc=0
"$ssm" perceive "$cell" --source sim --script "$script" --loops "$loops" --to "$mon" >"$out/perceive.json" 2>"$out/perceive.err" || prc=$?
sleep 0.3
stop
mrc=0 rrc=0
wait "$mpid" || mrc=$?
wait "$rpid" || rrc=$?
trap - INT TERM
cat "$out/perceive.json" "$out/robot_stats.json" 2>/dev/null || true
# Each process must have ended well (Ctrl-C included): one that did not fails the run, named.
failed=0
for p in "perceive $prc" "monitor $mrc" "robot $rrc"; do
  set -- $p
  if [ "$2" != 0 ]; then
    echo "run_online.sh: ssm $1 ended with exit $2; the last line of $out/$1.err: $(tail -n 1 "$out/$1.err")" >&2
    failed=1
  fi
done
exit "$failed"
