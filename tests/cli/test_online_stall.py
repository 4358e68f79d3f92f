#!/usr/bin/env python3
"""A stalled monitor and the queues of its sockets (spec/channel.md).

`ssm monitor --listen` runs with `ssm robot` (joint values every 10 ms) and
`ssm perceive --source sim` (10 fps) on Unix datagram sockets, and is stopped
(SIGSTOP) twice for 0.6 s while they send. Linux queues 10 datagrams per Unix
socket, so:
- with one socket for both, the robot's joint messages fill the queue within
  0.1 s and the socket refuses the frames that follow: perceive counts them as
  not_sent (at least one). This is the condition --listen-joints removes; it
  also shows that the stalls happened;
- with --listen-joints (the joint messages on a socket of their own), no frame
  is refused by the socket (not_sent 0): the six frames of a stall wait in the
  frames' own queue; the same holds for the monitor `ssm run` starts, stalled
  the same way (it starts the three so);
- either way, every frame is accounted for by the monitor's counts (accepted,
  or STALE/LOST for timing), no other channel fault occurs on either stream,
  every step the monitor made while a stream had a fault is STOP, and the
  monitor took the robot's joint messages (at least 300 of the about 700
  sent, so a monitor that does not read the joints' socket fails); the
  stalls met frames (at least one STALE or refused per stall), and perceive
  made its 60 frames (under `ssm run`, interrupted after 6 s, as many as the
  machine rendered: not counted);
- --listen-joints is refused when it names the --listen or --decisions-to
  socket (also as another spelling of the same path), naming both options;
  it is refused without --listen.
Usage: test_online_stall.py SSM CELL OUT_DIR
Verifies: REQ-CHN-010, REQ-CHN-012
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import time

from online_support import account, children_of

ssm, cell, out = sys.argv[1:4]
FRAMES, FPS = "60", "10"
STALLS = (2.0, 4.0)  # seconds after perceive starts
STALL_S = 0.6
failures = []
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)


def run(name, own_joint_socket):
    """The three with the monitor stalled; (perceive's counts, the monitor's stream counts, its steps)."""
    d = os.path.join(out, name)
    os.makedirs(d)
    mon_addr, joint_addr, rob_addr = (f"unix:{d}/{n}.sock" for n in ("monitor", "joints", "robot"))
    mon_cmd = [ssm, "monitor", cell, "--listen", mon_addr, "--decisions-to", rob_addr]
    if own_joint_socket:
        mon_cmd += ["--listen-joints", joint_addr]
    to_monitor = joint_addr if own_joint_socket else mon_addr
    with open(os.path.join(d, "monitor.jsonl"), "w") as mo, open(os.path.join(d, "robot.jsonl"), "w") as ro:
        mon = subprocess.Popen(mon_cmd, stdout=mo, stderr=subprocess.PIPE, text=True)
        rob = subprocess.Popen([ssm, "robot", cell, "--listen", rob_addr, "--monitor", to_monitor], stdout=ro,
                               stderr=subprocess.PIPE, text=True)
        time.sleep(1.0)
        per = subprocess.Popen([ssm, "perceive", cell, "--source", "sim", "--script", "wrist", "--fps", FPS,
                                "--frames", FRAMES, "--to", mon_addr], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
        t0 = time.monotonic()
        for at in STALLS:
            time.sleep(max(0.0, t0 + at - time.monotonic()))
            mon.send_signal(signal.SIGSTOP)
            time.sleep(STALL_S)
            mon.send_signal(signal.SIGCONT)
        per_out, per_err = per.communicate(timeout=60)
        time.sleep(0.5)
        mon.send_signal(signal.SIGINT)
        mon_err = mon.communicate(timeout=20)[1]
        rob.send_signal(signal.SIGINT)
        rob_err = rob.communicate(timeout=20)[1]
    if per.returncode or mon.returncode or rob.returncode:
        failures.append(f"{name}: exit status perceive {per.returncode}, monitor {mon.returncode}, robot "
                        f"{rob.returncode}: {per_err[-500:]} {mon_err[-500:]} {rob_err[-500:]}")
        return None
    steps = [json.loads(x) for x in open(os.path.join(d, "monitor.jsonl"))]
    return json.loads(per_out), mon_err, steps


def check(name, result, frames):
    """The counts of one run (perceive made `frames` frames, if given); the frames the socket refused."""
    perceived, mon_err, steps = result
    # Every frame of a stall waits longer than 50 ms (STALE): refused for timing, not counted against.
    problems, _, summary, counts = account(name, perceived, mon_err, 1.0)
    failures.extend(problems)
    if not counts:
        return -1
    hum, rob = counts
    if frames is not None and perceived["frames"] != frames:
        failures.append(f"{name}: perceive made {perceived['frames']} frames, not {frames}")
    # Frames were on the way during both stalls (they waited, or were refused): else a
    # run without refusals would show nothing.
    if hum["STALE"] + perceived["not_sent"] < len(STALLS):
        failures.append(f"{name}: {hum['STALE']} frames STALE and {perceived['not_sent']} refused: the stalls "
                        f"met no frame")
    moving = [s for s in steps if (s["channel"]["human"] or s["channel"]["robot"]) and s["mode"] != "STOP"]
    if moving:
        failures.append(f"{name}: {len(moving)} steps with a channel fault were not STOP: {moving[0]}")
    if rob["accepted"] < 300:
        failures.append(f"{name}: only {rob['accepted']} joint messages accepted")
    print(f"{name}: {summary}")
    return perceived["not_sent"]


def run_command():
    """`ssm run` with its monitor stalled, then interrupted; the same counts as run()."""
    d = os.path.join(out, "ssm_run")
    p = subprocess.Popen([ssm, "run", cell, "--source", "sim", "--script", "wrist", "--fps", FPS, "--out", d],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    mon = None
    while mon is None and time.monotonic() - t0 < 10:
        time.sleep(0.1)
        kids = children_of(p.pid)
        mon = kids.get("monitor") if "perceive" in kids else None
    if mon is None:
        p.kill()
        failures.append("ssm run: no monitor and perceive within 10 s")
        return None
    t0 = time.monotonic()
    for at in STALLS:
        time.sleep(max(0.0, t0 + at - time.monotonic()))
        os.kill(mon, signal.SIGSTOP)
        time.sleep(STALL_S)
        os.kill(mon, signal.SIGCONT)
    time.sleep(max(0.0, t0 + int(FRAMES) / int(FPS) - time.monotonic()))
    p.send_signal(signal.SIGINT)
    err = p.communicate(timeout=30)[1]
    if p.returncode:
        failures.append(f"ssm run: exit {p.returncode}: {err[-300:]}")
        return None
    steps = [json.loads(x) for x in open(os.path.join(d, "monitor.jsonl"))]
    return json.load(open(os.path.join(d, "perceive.json"))), open(os.path.join(d, "monitor.err")).read(), steps


shared = run("one_socket", False)
own = run("own_joint_socket", True)
if shared and check("one socket", shared, int(FRAMES)) < 1:
    failures.append("one socket: no frame was refused by the socket: the stalls did not fill its queue, so the "
                    "second run shows nothing")
if own and check("--listen-joints", own, int(FRAMES)) != 0:
    failures.append("--listen-joints: the socket refused frames although the joint messages had their own queue")
whole = run_command()
# Interrupted FRAMES / FPS seconds after perceive started: as many frames as a loaded machine rendered.
if whole and check("ssm run", whole, None) != 0:
    failures.append("ssm run: the socket refused frames although the joint messages had their own queue")

# Refusals: the same socket twice, and the option outside the online monitor.
d = os.path.join(out, "refusals")
os.makedirs(d)
for joints, other in ((f"unix:{d}/m.sock", "--listen"), (f"unix:{d}/./m.sock", "--listen"),
                      (f"unix:{d}/r.sock", "--decisions-to")):
    r = subprocess.run([ssm, "monitor", cell, "--listen", f"unix:{d}/m.sock", "--decisions-to", f"unix:{d}/r.sock",
                        "--listen-joints", joints, "--steps", "1"], capture_output=True, text=True, timeout=20)
    if r.returncode != 2 or "--listen-joints" not in r.stderr or other not in r.stderr:
        failures.append(f"--listen-joints {joints}: expected a usage error naming it and {other}, got "
                        f"{r.returncode}: {r.stderr.strip()[-300:]}")
r = subprocess.run([ssm, "monitor", cell, "--listen-joints", f"unix:{d}/j.sock"], capture_output=True, text=True,
                   input="", timeout=20)
if r.returncode != 2 or "--listen-joints" not in r.stderr:
    failures.append(f"--listen-joints without --listen: expected a usage error, got {r.returncode}: {r.stderr[-300:]}")

if failures:
    print("FAIL:")
    for f in failures:
        print(" -", f)
    sys.exit(1)
print("PASS")
