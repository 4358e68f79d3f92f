#!/usr/bin/env python3
"""`ssm perceive --source folder:DIR`: a session folder written live (spec/channel.md).

A simulated session (scenario A's wrist approach, 5 fps, 320 x 240) is written
into a live folder frame by frame in real time, as a capture process and
OpenPose --write_json would write it, while `ssm perceive` watches the folder
and sends to `ssm monitor --listen`, which `ssm robot` closes the loop for.
Each depth file is renamed into place with its modification time set to the
frame's capture (start + k / 5 s); each keypoints file is written in two
parts 0.25 s apart (read early, it would not parse). Injected on the way:
- files already in the folder when perceive starts (not taken);
- a keypoints file whose depth never comes (not used after --pair-timeout);
- a keypoints file that is not JSON and a depth file that is not 16-bit
  (each named, not sent);
- a file named otherwise (ignored);
- a frame completed after a later one (not used: out of order).
Checked: perceive's counts name each injection once and nothing else; every
other frame was sent once, in order, with the capture time of its depth file;
its persons equal `ssm lift` of the same files exactly; the monitor accepted
and stepped every one of them (no channel fault on the frames' stream).
With MODE "mask" the robot also sends its joint values to perceive
(`ssm robot --joints-to`, `ssm perceive --listen-joints`): every frame must be
lifted with the robot masked at a report at most --mask-age (20 ms) from its
capture, and its persons must equal `ssm lift --robot-mask` of the same files
with a joint log holding, at each frame's time, the values perceive logged.
Usage: test_perceive_folder.py SSM CELL OUT_DIR [mask]
Verifies: REQ-CHN-014, REQ-CHN-015
"""
import json
import os
import shutil
import struct
import subprocess
import sys
import time
import zlib

ssm, cell, out = sys.argv[1:4]
MASK = sys.argv[4:5] == ["mask"]
FPS, N = 5, 36
UNPAIRED, NOT_JSON, NOT_16BIT, LATE = 8, 12, 16, 20  # frame numbers of the injections; LATE comes after LATE + 2
failures = []
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)
sess, live = os.path.join(out, "session"), os.path.join(out, "live")
r = subprocess.run([ssm, "simulate", "--script", "wrist", "--seed", "1", "--fps", str(FPS), "--width", "320",
                    "--height", "240", "--no-color", "--out", sess], capture_output=True, text=True)
if r.returncode != 0:
    sys.exit("ssm simulate failed: " + r.stderr)
meta = json.load(open(os.path.join(sess, "session.json")))
frames = meta.pop("frames")[:N]
meta.pop("ground_truth", None)
meta.pop("joints", None)
os.makedirs(os.path.join(live, "keypoints"))
os.makedirs(os.path.join(live, "depth"))
for key in ("intrinsics", "calibration"):
    shutil.copy(os.path.join(sess, meta[key]), os.path.join(live, os.path.basename(meta[key])))
    meta[key] = os.path.basename(meta[key])
json.dump(meta, open(os.path.join(live, "session.json"), "w"))


def stem(k):
    return "%06d" % k


def write_keypoints(k, data, pause=0.0):
    path = os.path.join(live, "keypoints", stem(k) + "_keypoints.json")
    with open(path, "wb") as f:
        f.write(data[:len(data) // 2])
        f.flush()
        time.sleep(pause)
        f.write(data[len(data) // 2:])


def write_depth(k, data, mtime):
    tmp = os.path.join(live, "depth", "." + stem(k) + ".png.part")
    open(tmp, "wb").write(data)
    os.utime(tmp, (mtime, mtime))
    os.rename(tmp, os.path.join(live, "depth", stem(k) + ".png"))


def png8(w, h):
    """An 8-bit greyscale PNG (a depth image must be 16-bit)."""
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
    raw = b"".join(b"\0" + b"\x80" * w for _ in range(h))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def files(k):
    f = frames[k]
    return open(os.path.join(sess, f["keypoints"]), "rb").read(), open(os.path.join(sess, f["depth"]), "rb").read()


# Already there at the start: frames 0 and 1 (perceive must not take them).
for k in (0, 1):
    kp, dp = files(k)
    write_depth(k, dp, time.time())
    write_keypoints(k, kp)

sock = lambda name: "unix:" + os.path.join(out, name)  # noqa: E731
monitor = subprocess.Popen([ssm, "monitor", cell, "--listen", sock("monitor.sock"), "--decisions-to",
                            sock("robot.sock")], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
if MASK:  # usage errors, each named
    keypoint_cell = os.path.join(out, "keypoint_cell.json")  # robot keypoints, no joint values
    with open(keypoint_cell, "w") as f:
        json.dump({"format": "ssm-cell/1", "human": {"keypoints": "COCO18"},
                   "robot": {"keypoints": [{"name": "end_effector", "r_s": 0.0, "r_compen": 0.06}]},
                   "separation": {"s_p": 0.05, "s_p_red": 0.20},
                   "resume": {"hysteresis": 0.0, "hold": 0.0, "restart": "manual"},
                   "data": {"max_human_age": 0.2, "max_robot_age": 0.2}}, f)
    no_joints = "the cell " + keypoint_cell + " gives robot keypoints, not joint values"
    for args, needle in (
            (["perceive", keypoint_cell, "--source", "folder:" + live, "--to", sock("u.sock")], no_joints),
            (["perceive", keypoint_cell, "--source", "sim", "--script", "wrist", "--to", sock("u.sock")], no_joints),
            (["robot", keypoint_cell, "--listen", sock("u_robot.sock"), "--monitor", sock("u.sock")],
             "\nssm robot: " + no_joints),  # named once, not "ssm robot: ssm robot: "
            (["monitor", keypoint_cell, "--listen", sock("u_mon.sock"), "--decisions-to", sock("u.sock")],
             "--listen: " + no_joints),
            (["perceive", cell, "--source", "folder:" + live, "--to", sock("u.sock"), "--mask-age", "5"],
             "--mask-age: needs --listen-joints ADDR"),
            (["perceive", cell, "--source", "folder:" + live, "--to", sock("u.sock"), "--listen-joints",
              sock("u.sock")], "--listen-joints " + sock("u.sock") + " is also --to"),
            (["perceive", cell, "--source", "sim", "--script", "wrist", "--to", sock("u.sock"), "--listen-joints",
              sock("v.sock")], "--listen-joints: not an option of --source sim"),
            (["robot", cell, "--listen", sock("u_robot.sock"), "--monitor", sock("u.sock"), "--joints-to",
              sock("u.sock")], "--joints-to " + sock("u.sock") + " is also --monitor"),
            # the same socket spelt otherwise is the same address (the monitor's: test_online_stall)
            (["robot", cell, "--listen", sock("u_robot2.sock"), "--monitor", sock("u.sock"), "--joints-to",
              sock("./u_robot2.sock")], "--joints-to " + sock("./u_robot2.sock") + " is also --listen")):
        try:
            u = subprocess.run([ssm] + args, capture_output=True, text=True, timeout=20)
        except subprocess.TimeoutExpired:  # not refused: it ran
            failures.append(f"ssm {args[0]} {' '.join(args[3:])}: still running after 20 s; expected exit 2 and "
                            f"{needle!r}")
            continue
        if u.returncode != 2 or needle not in u.stderr:
            failures.append(f"ssm {args[0]} {' '.join(args[3:])}: exit {u.returncode}, {u.stderr.strip()!r}; "
                            f"expected exit 2 and {needle!r}")
mask_to = ["--joints-to", sock("perceive_joints.sock")] if MASK else []
mask_from = ["--listen-joints", sock("perceive_joints.sock")] if MASK else []
robot_stats = os.path.join(out, "robot_stats.json")
robot = subprocess.Popen([ssm, "robot", cell, "--listen", sock("robot.sock"), "--monitor", sock("monitor.sock"),
                          "--stats", robot_stats] + mask_to, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
log = os.path.join(out, "sent.jsonl")
perceive = subprocess.Popen([ssm, "perceive", cell, "--source", "folder:" + live, "--to", sock("monitor.sock"),
                             "--pair-timeout", "500", "--idle", "3", "--log", log] + mask_from,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
time.sleep(1.5)  # the three start (under the sanitizers)
start = time.time()
expected = []
for k in range(2, N):
    if k == LATE:
        continue
    at = start + (k - 2) / FPS
    time.sleep(max(0.0, at - time.time()))
    kp, dp = files(k)
    if k == NOT_JSON:
        kp = b'{"version": 1.3, "people": [' + b"x" * 40
    if k == NOT_16BIT:
        dp = png8(320, 240)
    if k != UNPAIRED:
        write_depth(k, dp, at)
    write_keypoints(k, kp, 0.25 if k % 3 == 0 else 0.0)
    if k not in (UNPAIRED, NOT_JSON, NOT_16BIT):
        expected.append((stem(k), at))
    if k == LATE + 2:  # the late frame, completed after a later one
        kp, dp = files(LATE)
        write_depth(LATE, dp, at)
        write_keypoints(LATE, kp)
open(os.path.join(live, "keypoints", "README.txt"), "w").write("not a frame\n")
try:
    p_out, p_err = perceive.communicate(timeout=60)
except subprocess.TimeoutExpired:
    perceive.kill()
    p_out, p_err = perceive.communicate()
    failures.append("perceive did not end 3 s after the last frame (--idle 3)")
time.sleep(0.3)
for p in (robot, monitor):
    p.send_signal(2)
m_out, m_err = monitor.communicate(timeout=30)
robot.wait(timeout=30)

counts = json.loads(p_out.strip().splitlines()[-1]) if p_out.strip() else {}
want = {"frames": len(expected), "unreadable": 2, "out_of_order": 1, "unpaired": 1, "ignored": 1}
for key, v in want.items():
    if counts.get(key) != v:
        failures.append(f"perceive counted {key} = {counts.get(key)}, expected {v}")
for needle in (stem(NOT_JSON) + "_keypoints.json", stem(NOT_16BIT) + ".png", "frame " + stem(UNPAIRED),
               "frame " + stem(LATE), "README.txt"):
    if needle not in p_err:
        failures.append(f"perceive's standard error does not name {needle}")
sent = [json.loads(x) for x in open(log)] if os.path.exists(log) else []
if [s["stem"] for s in sent] != [e[0] for e in expected]:
    failures.append(f"sent frames {[s['stem'] for s in sent]}, expected {[e[0] for e in expected]}")
# Capture times: the depth files' modification times on the monotonic clock (their spacing exact to 1 ms).
for a, b in zip(zip(sent, sent[1:]), zip(expected, expected[1:])):
    got, want_s = (a[1]["capture_ns"] - a[0]["capture_ns"]) * 1e-9, b[1][1] - b[0][1]
    if abs(got - want_s) > 1e-3:
        failures.append(f"frame {a[1]['stem']}: capture {got:.4f} s after the previous, expected {want_s:.4f}")
        break
# The persons equal `ssm lift` of the same files (the cell's keypoints).
lift = subprocess.run([ssm, "lift", sess], capture_output=True, text=True)
lifted = [json.loads(x) for x in lift.stdout.splitlines()]
human = set(json.loads(subprocess.run([ssm, "matrix", cell, "--format", "json"], capture_output=True,
                                      text=True).stdout)["human"])  # the cell's keypoints
masked_lift, mask_changed = {}, 0
if MASK:
    # Each frame masked at a report within 20 ms of its capture; the same lift
    # offline: the session with a joint log of those values at the frames' times.
    masks = [(s["stem"], s.get("mask")) for s in sent]
    for name, m in masks:
        if m is None:
            failures.append(f"frame {name} was lifted without the robot mask")
        elif abs(m["capture_ns"] - next(s["capture_ns"] for s in sent if s["stem"] == name)) > 20e6:
            failures.append(f"frame {name}: its mask's joint report is more than 20 ms from its capture")
    if counts.get("mask", {}).get("masked") != len(sent) or counts["mask"].get("unmasked") != 0:
        failures.append(f"perceive's mask counts {counts.get('mask')}, expected {len(sent)} masked")
    # The robot sent perception a report with each one to the monitor, and counted what the socket
    # refused: perception cannot have accepted more than the socket took.
    rs = json.load(open(robot_stats)) if os.path.exists(robot_stats) else {}
    to_p = rs.get("joint_messages_to_perception", {})
    accepted = counts.get("mask", {}).get("joints", {}).get("accepted", 0)
    to_monitor = rs.get("joint_messages", {}).get("sent")
    if to_p.get("sent") != to_monitor or not 0 < accepted <= to_p["sent"] - to_p["not_sent"]:
        failures.append(f"robot's reports to perception {to_p} (to the monitor {rs.get('joint_messages')}), "
                        f"perception accepted {accepted}")
    copy = os.path.join(out, "session_masked")
    shutil.copytree(sess, copy)
    names = open(os.path.join(sess, "joints.csv")).readline().strip().split(",")
    with open(os.path.join(copy, "joints.csv"), "w") as f:
        f.write(",".join(names) + "\n")
        for name, m in masks:
            if m is not None:
                f.write(",".join([repr(frames[int(name)]["t"])] + [repr(v) for v in m["q"]]) + "\n")
    ml = subprocess.run([ssm, "lift", copy, "--robot-mask"], capture_output=True, text=True)
    if ml.returncode != 0:
        failures.append("ssm lift --robot-mask failed: " + ml.stderr)
    masked_lift = {k: json.loads(x) for k, x in enumerate(ml.stdout.splitlines())}
    mask_changed = sum(masked_lift.get(int(s["stem"]), {}).get("persons") != lifted[int(s["stem"])]["persons"]
                       for s in sent)
same = 0
for s in sent:
    n = int(s["stem"])
    ref = (masked_lift.get(n, {}) if s.get("mask") else lifted[n]).get("persons", [])  # masked: ssm lift --robot-mask
    ours = [{k: v for k, v in p["keypoints"].items()} for p in s["persons"]]
    theirs = [{k: v for k, v in p["keypoints"].items() if k in human} for p in ref]
    same += ours == theirs
if same != len(sent) or not sent:
    failures.append(f"persons equal to ssm lift's in {same} of {len(sent)} frames")
# The monitor accepted and stepped every frame sent.
steps = [json.loads(x) for x in m_out.splitlines() if x.strip()]
stepped = {x.get("capture_ns") for x in steps if not x["channel"]["human"]}
missing = [s["stem"] for s in sent if s["capture_ns"] not in stepped]
if missing:
    failures.append(f"the monitor did not step frames {missing}")
print(f"folder source{' with the robot mask' if MASK else ''}: {counts}; persons equal to ssm lift"
      f"{' --robot-mask' if MASK else ''} in {same} of {len(sent)}"
      f"{f' (the mask changed {mask_changed} of them)' if MASK else ''}; "
      f"{len(sent) - len(missing)} of {len(sent)} stepped by the monitor")
for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
