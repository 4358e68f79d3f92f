#!/usr/bin/env python3
"""The online pipeline against the offline replay (spec/channel.md).

`ssm perceive --source sim`, `ssm monitor --listen` and `ssm robot` run as three
processes on one host, joined by the safety channel (UDP on 127.0.0.1 and a
Unix datagram socket); the same script is simulated and replayed offline with
the same cell. Checked:
- every frame perceive made is accounted for by the monitor's own counts:
  accepted and stepped, or refused for timing only (STALE: more than 50 ms on
  the way; LOST: the next frame after one the socket refused, which perceive
  counts as not_sent), at most 10 % of the frames refused so (a loaded
  machine stalls a process; the counts are printed); any other channel fault
  fails, on either stream;
- the modes of the online frame steps equal the offline replay's for the same
  frame (perceive's --log gives each frame's capture time), for at least 90 %
  of the frames compared (the robot runs on the wall clock online; the figure
  is printed); compared are the frames younger than the cell's data age when
  stepped, at least a quarter of them; an older one must be STOP online
  (STALE_HUMAN, which the replay cannot see: a loaded machine makes them);
- the loop is closed through the processes: during every STOP that lasts, the
  joint values the robot sends the monitor stop changing once the arm's
  stopping time (0.08 s; 0.3 s allowed) has passed;
- the robot applied decisions and reports latency; it ends stopped;
- with nobody listening, perceive counts every frame as refused by the socket
  (not_sent) and logs each so;
- `ssm run` starts the three itself: a whole script ends with every frame
  accounted for as above and the robot stopped; SIGINT in the middle stops all three within
  a few seconds, the robot's last line "robot side stopped" at speed 0; SIGKILL
  of `ssm run` itself ends the three the same way (parent-death signal);
- a process of `ssm run` that fails fails the run, named with its exit and last line: perceive
  refusing an argument (exit 2), the monitor killed mid-script (exit 1, the robot stopped); a cell
  without joint values is refused before anything starts; scripts/run_online.sh exits 1 naming
  perceive when it refuses an argument.
Usage: test_online.py SSM CELL OUT_DIR [FPS]
Verifies: REQ-CHN-010, REQ-CHN-011, REQ-CHN-012, REQ-EVD-006
"""
import json
import os
import re
import shutil
import socket
import subprocess
import sys
import time

from online_support import account, children_of

ssm, cell, out = sys.argv[1:4]
fps = sys.argv[4] if len(sys.argv) > 4 else "5"
MIN_SAME = 0.90  # the robot runs on the wall clock: a loaded machine shifts a few transitions
MAX_TIMING = 0.10  # of the frames refused for timing, at most
AGE = {"STALE_HUMAN", "STALE_ROBOT"}  # the kernel's data-age faults: a frame too old when stepped
MIN_FRESH = 0.25  # of the frames young enough when stepped to compare with the offline replay, at least
failures = []
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)


def free_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


# Offline: the same script, seed and rate, simulated then replayed.
sess, rep = os.path.join(out, "session"), os.path.join(out, "replay")
for cmd in ([ssm, "simulate", "--script", "wrist", "--seed", "1", "--fps", fps, "--out", sess],
            [ssm, "replay", sess, "--config", cell, "--out", rep]):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        print("FAIL:", " ".join(cmd), r.stderr[-2000:])
        sys.exit(1)
offline = [json.loads(x) for x in open(os.path.join(rep, "decisions.jsonl"))]

mon_addr = f"udp:127.0.0.1:{free_port()}"
rob_addr = "unix:" + os.path.join(out, "robot.sock")
stats = os.path.join(out, "robot_stats.json")
plog = os.path.join(out, "perceive.jsonl")
with open(os.path.join(out, "monitor.jsonl"), "w") as mo, open(os.path.join(out, "robot.jsonl"), "w") as ro:
    mon = subprocess.Popen([ssm, "monitor", cell, "--listen", mon_addr, "--decisions-to", rob_addr], stdout=mo,
                           stderr=subprocess.PIPE, text=True)
    rob = subprocess.Popen([ssm, "robot", cell, "--listen", rob_addr, "--monitor", mon_addr, "--stats", stats],
                           stdout=ro, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    per = subprocess.run([ssm, "perceive", cell, "--source", "sim", "--script", "wrist", "--seed", "1", "--fps", fps,
                          "--to", mon_addr, "--log", plog], capture_output=True, text=True)
    time.sleep(0.5)
    mon.send_signal(2)
    mon_err = mon.communicate(timeout=20)[1]
    time.sleep(0.3)
    rob.send_signal(2)
    rob_err = rob.communicate(timeout=20)[1]
if per.returncode != 0 or mon.returncode != 0 or rob.returncode != 0:
    print("FAIL: exit status perceive", per.returncode, "monitor", mon.returncode, "robot", rob.returncode)
    print(per.stderr[-1000:], mon_err[-1000:], rob_err[-1000:])
    sys.exit(1)
perceived = json.loads(per.stdout)
sent = perceived["frames"]
problems, accepted, summary, _ = account("perceive and monitor", perceived, mon_err, MAX_TIMING)
failures += problems
if sent != len(offline):
    failures.append(f"{sent} frames sent, offline {len(offline)}")
steps = [json.loads(x) for x in open(os.path.join(out, "monitor.jsonl"))]
# Each accepted frame's own step: the first with its capture time and no human fault.
frame_of = {x["capture_ns"]: x["frame"] for x in map(json.loads, open(plog))}
framed, seen = [], set()
for s in steps:
    if not s["channel"]["human"] and s["capture_ns"] in frame_of and s["capture_ns"] not in seen:
        seen.add(s["capture_ns"])
        framed.append(s)
if len(framed) != accepted:
    failures.append(f"{len(framed)} steps on frames perceive logged, {accepted} frames accepted")
# A frame older than the cell's data age when stepped is STOP online (the kernel's STALE_HUMAN/ROBOT), which
# the offline replay cannot see: compared are the others, at least a quarter of the frames.
fresh = [s for s in framed if not AGE & set(s["faults"])]
aged_moving = [s for s in framed if AGE & set(s["faults"]) and s["mode"] != "STOP"]
if aged_moving:
    failures.append(f"{len(aged_moving)} frames older than the data age did not STOP: {aged_moving[0]}")
same = sum(1 for s in fresh if s["mode"] == offline[frame_of[s["capture_ns"]]]["mode"])
n = len(fresh)
if n < MIN_FRESH * len(offline) or same < MIN_SAME * n:
    failures.append(f"online modes equal the offline replay's for {same} of {n} frames fresh when stepped "
                    f"(< {MIN_SAME:.0%}, or fewer than {MIN_FRESH:.0%} of {len(offline)} fresh)")
# Closed loop: the robot holds still through a lasting STOP (its joints as the monitor received them).
held, moved, run = 0, 0, []
for s in framed + [None]:
    if s is not None and s["mode"] == "STOP":
        run.append(s)
        continue
    settled = [x for x in run if x["now_ns"] - run[0]["now_ns"] >= 300e6]
    for a, b in zip(settled, settled[1:]):
        if max(abs(u - v) for u, v in zip(a["joints"], b["joints"])) > 1e-9:
            moved += 1
        else:
            held += 1
    run = []
if moved or held == 0:
    failures.append(f"during lasting STOPs the robot moved in {moved} of {moved + held} steps")
st = json.load(open(stats))
robot_lines = [json.loads(x) for x in open(os.path.join(out, "robot.jsonl"))]
if st["latency"]["samples"] < 0.9 * sent:
    failures.append(f"the robot applied {st['latency']['samples']} fresh decisions of {sent} frames")
if not robot_lines or robot_lines[-1].get("speed") != 0.0:
    failures.append("the robot did not end stopped")
modes = {m: sum(1 for s in framed if s["mode"] == m) for m in ("STOP", "REDUCED", "NORMAL")}
print(f"{sent} frames at {fps} fps: {summary}; online = offline for {same} of {n} fresh when stepped "
      f"({len(framed) - n} older than the data age); modes {modes}; "
      f"latency p50 {st['latency'].get('p50_ms', 0):.1f} ms, p99 {st['latency'].get('p99_ms', 0):.1f} ms, "
      f"max {st['latency'].get('max_ms', 0):.1f} ms (this build); held still in {held} STOP steps")

# Nobody listening: every frame is counted as refused by the socket, and logged so.
nobody_log = os.path.join(out, "nobody.jsonl")
r = subprocess.run([ssm, "perceive", cell, "--source", "sim", "--script", "wrist", "--fps", "30", "--frames", "5",
                    "--to", "unix:" + os.path.join(out, "nobody.sock"), "--log", nobody_log],
                   capture_output=True, text=True)
counted = json.loads(r.stdout) if r.returncode == 0 else {}
logged = [json.loads(x) for x in open(nobody_log)] if r.returncode == 0 else []
if counted.get("frames") != 5 or counted.get("not_sent") != 5 or [x["sent"] for x in logged] != [False] * 5:
    failures.append(f"perceive with nobody listening: exit {r.returncode}, {counted}, log {logged}: {r.stderr[-300:]}")
print(f"perceive with nobody listening: {counted}")


def robot_end(d):
    f = os.path.join(d, "robot.jsonl")
    lines = [json.loads(x) for x in open(f) if x.strip()] if os.path.exists(f) else []
    return lines[-1] if lines else {}


# `ssm run`: the three processes in one command, to the end of the script, then interrupted.
run1 = os.path.join(out, "run_whole")
r = subprocess.run([ssm, "run", cell, "--source", "sim", "--script", "wrist", "--fps", fps, "--out", run1],
                   capture_output=True, text=True, timeout=300)
run_summary = ""
if r.returncode != 0 or "script done" not in r.stderr:
    failures.append(f"ssm run: exit {r.returncode}: {r.stderr[-500:]}")
else:
    perceived = json.load(open(os.path.join(run1, "perceive.json")))
    problems, _, run_summary, _ = account("ssm run", perceived, open(os.path.join(run1, "monitor.err")).read(),
                                          MAX_TIMING)
    failures += problems
    if perceived["frames"] != len(offline):
        failures.append(f"ssm run: {perceived['frames']} frames sent, offline {len(offline)}")
if r.returncode == 0 and robot_end(run1).get("problem") != "robot side stopped":
    failures.append(f"ssm run: the robot did not end stopped: {robot_end(run1)}")
run2 = os.path.join(out, "run_interrupted")
p = subprocess.Popen([ssm, "run", cell, "--source", "sim", "--script", "wrist", "--fps", fps, "--loops", "5",
                      "--out", run2], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
time.sleep(4.0)
p.send_signal(2)
t0 = time.monotonic()
try:
    _, run_err = p.communicate(timeout=20)
except subprocess.TimeoutExpired:
    p.kill()
    run_err = ""
    failures.append("ssm run did not end within 20 s of SIGINT")
took = time.monotonic() - t0
end = robot_end(run2)
if p.returncode != 0 or "stopped by signal" not in run_err or end.get("speed") != 0.0 or \
        end.get("problem") != "robot side stopped":
    failures.append(f"ssm run after SIGINT: exit {p.returncode}, robot {end}: {run_err[-300:]}")
print(f"ssm run: to the end of the script, {run_summary}; interrupted, all three ended {took:.1f} s "
      f"after SIGINT with the robot stopped")


def alive(pid):
    try:
        return open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


# `ssm run` killed with SIGKILL: its three children end by themselves (parent-death signal), the robot stopped.
run3 = os.path.join(out, "run_killed")
p = subprocess.Popen([ssm, "run", cell, "--source", "sim", "--script", "wrist", "--fps", fps, "--loops", "5",
                      "--out", run3], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
time.sleep(4.0)
kids = list(children_of(p.pid).values())
p.kill()
p.wait()
t0 = time.monotonic()
while any(alive(k) for k in kids) and time.monotonic() - t0 < 20:
    time.sleep(0.05)
left = [k for k in kids if alive(k)]
end = robot_end(run3)
if len(kids) != 3 or left or end.get("speed") != 0.0 or end.get("problem") != "robot side stopped":
    failures.append(f"ssm run killed: children {kids}, still running after 20 s: {left}, robot {end}")
    for k in left:
        os.kill(k, 9)
print(f"ssm run killed with SIGKILL: {len(kids) - len(left)} of its {len(kids)} processes ended within "
      f"{time.monotonic() - t0:.1f} s; the robot's last line: {end.get('problem')}, speed {end.get('speed')}")

# A process of `ssm run` that fails is named, with its exit and last line, and fails the run:
# a refused argument (perceive's --seed) before the script, and the monitor killed while it plays
# (the other two are stopped, the robot at speed 0). A cell without joint values is refused first.
run4 = os.path.join(out, "run_bad_seed")
r = subprocess.run([ssm, "run", cell, "--source", "sim", "--script", "wrist", "--seed", "x", "--out", run4],
                   capture_output=True, text=True, timeout=60)
if r.returncode != 2 or "ssm perceive ended with exit 2" not in r.stderr or "--seed: 'x'" not in r.stderr or \
        "ssm perceive failed" not in r.stderr or robot_end(run4).get("speed") != 0.0:
    failures.append(f"ssm run with perceive refusing --seed x: exit {r.returncode}: {r.stderr[-400:]}")
keypoint_cell = os.path.join(out, "keypoint_cell.json")
with open(keypoint_cell, "w") as f:
    json.dump({"format": "ssm-cell/1", "human": {"keypoints": "COCO18"},
               "robot": {"keypoints": [{"name": "end_effector", "r_s": 0.0, "r_compen": 0.06}]},
               "separation": {"s_p": 0.05, "s_p_red": 0.20}}, f)
run5 = os.path.join(out, "run_keypoint_cell")
r = subprocess.run([ssm, "run", keypoint_cell, "--source", "sim", "--script", "wrist", "--out", run5],
                   capture_output=True, text=True, timeout=60)
if r.returncode != 2 or "gives robot keypoints, not joint values" not in r.stderr or os.path.exists(run5):
    failures.append(f"ssm run with a keypoint cell: exit {r.returncode}, folder made {os.path.exists(run5)}: "
                    f"{r.stderr[-300:]}")
run6 = os.path.join(out, "run_monitor_killed")
p = subprocess.Popen([ssm, "run", cell, "--source", "sim", "--script", "wrist", "--fps", fps, "--loops", "5",
                      "--out", run6], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
time.sleep(4.0)
os.kill(children_of(p.pid)["monitor"], 9)
try:
    _, run_err = p.communicate(timeout=20)
except subprocess.TimeoutExpired:
    p.kill()
    run_err = "(still running 20 s after its monitor was killed)"
end = robot_end(run6)
if p.returncode != 1 or "ssm monitor ended with exit 137" not in run_err or \
        "ssm monitor ended while the script played" not in run_err or end.get("speed") != 0.0:
    failures.append(f"ssm run with its monitor killed: exit {p.returncode}, robot {end}: {run_err[-400:]}")
# The robot's joint messages after the monitor died were refused by the socket, and counted so.
stats6 = os.path.join(run6, "robot_stats.json")
jm = json.load(open(stats6)).get("joint_messages", {}) if os.path.exists(stats6) else {}
if not 0 < jm.get("not_sent", 0) < jm.get("sent", 0):
    failures.append(f"ssm run with its monitor killed: the robot's joint messages {jm}, expected some not sent")
# The monitor counts its decision messages and those the socket refused: with nobody at
# --decisions-to, every one of its 3 steps' and its last STOP's.
nobody = os.path.join(out, "monitor_nobody")
os.makedirs(nobody)
r = subprocess.run([ssm, "monitor", cell, "--listen", f"unix:{nobody}/m.sock", "--decisions-to",
                    f"unix:{nobody}/nobody.sock", "--steps", "3", "--timeout", "50"], capture_output=True, text=True,
                   timeout=60)
m = re.search(r"(\d+) steps; .*; decisions (\{.*?\})", r.stderr)
if r.returncode != 0 or not m or (m.group(1), json.loads(m.group(2))) != ("3", {"sent": 4, "not_sent": 4}):
    failures.append(f"monitor with nobody at --decisions-to: exit {r.returncode}: {r.stderr[-400:]}")

# scripts/run_online.sh (the measurements' pipeline, REQ-EVD-006) fails the same way: perceive
# refusing --loops x is named and the script exits 1 (so measure_latency writes no record).
script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "run_online.sh")
r = subprocess.run([script, ssm, cell, "wrist", "x", os.path.join(out, "run_online_bad_loops")], capture_output=True,
                   text=True, timeout=60)
if r.returncode != 1 or "ssm perceive ended with exit 2" not in r.stderr or "--loops: 'x'" not in r.stderr:
    failures.append(f"run_online.sh with perceive refusing --loops x: exit {r.returncode}: {r.stderr[-400:]}")
print("ssm run: a refused --seed, a keypoint cell and a killed monitor each fail the run, named; "
      "run_online.sh names a refused --loops")
for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
