#!/usr/bin/env python3
"""`ssm monitor` as a long-running process (REQ-CLI-008), driven through a pipe.

- each decision is flushed: the decision of line 1 is read before line 2 is written;
- a producer that stalls: STOP with the kernel's stale-data faults at the deadline,
  again at each deadline, then NORMAL once frames return (automatic restart);
- a blank line is a bad frame (STOP, FRAME); an over-long line is a bad frame;
- the end of the input gives a last STOP decision "end of input";
- with manual restart, SIGUSR1 releases the latch, logged as a STOP line;
- --deadline is checked.
Usage: test_monitor_stream.py SSM CELL
Verifies: REQ-CLI-002, REQ-CLI-008, REQ-CLI-009
"""
import json
import select
import subprocess
import sys
import time

ssm, cell = sys.argv[1:3]
failures = []

KP = {n: [2.0, 2.0, 2.0, 0.9] for n in ("nose", "neck", "r_shoulder", "r_elbow", "l_shoulder", "l_elbow", "l_wrist",
                                         "r_hip", "r_knee", "r_ankle", "l_hip", "l_knee", "l_ankle", "r_eye", "l_eye",
                                         "r_ear", "l_ear", "r_wrist")}


def frame(t):
    return json.dumps({"t": t, "persons": [{"keypoints": KP}],
                       "robot": {"joints": {"LShoulderPitch": 0.2, "LShoulderRoll": 0.1, "LElbowYaw": -0.5,
                                            "LElbowRoll": -0.6, "LWristYaw": 0.0}}}) + "\n"


def read_decision(p, timeout):
    r, _, _ = select.select([p.stdout], [], [], timeout)
    if not r:
        return None
    line = p.stdout.readline()
    return json.loads(line) if line else None


p = subprocess.Popen([ssm, "monitor", cell, "--deadline", "300"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                     stderr=subprocess.PIPE, text=True, bufsize=1)
t0 = time.monotonic()
p.stdin.write(frame(1.0))
p.stdin.flush()
d = read_decision(p, 5)
if d is None or d["mode"] != "NORMAL" or d["faults"]:
    failures.append(f"first frame: not NORMAL within 5 s (flushed?): {d}")
# Stall: STOP at the deadline, with the kernel's stale faults, and again.
stalls = []
for _ in range(3):
    d = read_decision(p, 3)
    stalls.append(d)
gap = time.monotonic() - t0
if any(s is None for s in stalls):
    failures.append(f"stalled producer: decisions {stalls}")
else:
    for s in stalls:
        if s["mode"] != "STOP" or "STALE_HUMAN" not in s["faults"] or "FRAME" in s["faults"] or \
                "no frame within the deadline (300 ms)" not in s.get("problem", ""):
            failures.append(f"stall decision: {s}")
    if gap < 0.8:
        failures.append(f"three deadline decisions after {gap:.2f} s: faster than the 300 ms deadline")
# Frames return, in the producer's clock (the stall took about a second).
tnow = 1.0 + (time.monotonic() - t0) + 0.05
p.stdin.write(frame(tnow))
p.stdin.flush()
d = read_decision(p, 5)
if d is None or d["mode"] != "NORMAL":
    failures.append(f"after the stall, a fresh frame: {d}")
p.stdin.write("\n")
p.stdin.flush()
d = read_decision(p, 5)
if d is None or d["mode"] != "STOP" or "FRAME" not in d["faults"] or "blank line" not in d.get("problem", ""):
    failures.append(f"blank line: {d}")
p.stdin.write("[" + " " * (1 << 20) + "]\n")
p.stdin.flush()
d = read_decision(p, 10)
if d is None or d["mode"] != "STOP" or "line longer than 1048576 bytes" not in d.get("problem", ""):
    failures.append(f"over-long line: {d}")
p.stdin.close()
d = read_decision(p, 5)
if d is None or d["mode"] != "STOP" or d.get("problem") != "end of input":
    failures.append(f"end of input: {d}")
if p.wait(10) != 0:
    failures.append(f"exit {p.returncode}")
p.stderr.read()

# Manual restart: a bad frame latches STOP; good frames do not release it; SIGUSR1 does.
import os
import signal
import tempfile
manual = json.load(open(cell))
manual["resume"]["restart"] = "manual"
mcell = os.path.join(tempfile.mkdtemp(prefix="ssm_stream_"), "manual.json")
json.dump(manual, open(mcell, "w"))
p = subprocess.Popen([ssm, "monitor", mcell, "--deadline", "0"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                     stderr=subprocess.PIPE, text=True, bufsize=1)
seq = []
for line in ("{bad\n", frame(1.0), frame(1.02)):
    p.stdin.write(line)
    p.stdin.flush()
    seq.append(read_decision(p, 5))
if any(x is None or x["mode"] != "STOP" for x in seq) or "LATCHED" not in seq[-1]["flags"]:
    failures.append(f"manual restart: a bad frame must latch STOP: {seq}")
p.send_signal(signal.SIGUSR1)
d = read_decision(p, 5)
if d is None or d["mode"] != "STOP" or "latch released (SIGUSR1)" not in d.get("problem", "") or d["faults"]:
    failures.append(f"SIGUSR1: no release line: {d}")
p.stdin.write(frame(1.04))
p.stdin.flush()
d = read_decision(p, 5)
if d is None or d["mode"] != "NORMAL" or "LATCHED" in d["flags"]:
    failures.append(f"after the release, a good frame: {d}")
p.stdin.close()
p.wait(10)
p.stdout.read()
p.stderr.read()

r = subprocess.run([ssm, "monitor", cell, "--deadline", "-5"], input="", capture_output=True, text=True)
if r.returncode != 2 or "--deadline: '-5' is not a whole number of milliseconds" not in r.stderr:
    failures.append(f"--deadline -5: exit {r.returncode}: {r.stderr}")
r = subprocess.run([ssm, "monitor", cell, "--deadline", "0"], input=frame(1.0), capture_output=True, text=True)
if r.returncode != 0 or len(r.stdout.splitlines()) != 2:
    failures.append(f"--deadline 0 (none): exit {r.returncode}: {r.stdout}")
for f in failures:
    print("FAIL", f)
print(f"monitor stream: {'FAIL' if failures else 'PASS'}")
sys.exit(1 if failures else 0)
