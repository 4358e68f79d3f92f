#!/usr/bin/env python3
"""Writes the scripted approaches of the paper's scenarios as `ssm monitor`
frame files (robot frame, metres, 10 Hz), deterministic:

  approach_a.jsonl  the right wrist approaches the Nao's left end effector to
                    0.15 m and leaves again (scenario A: REDUCED, STOP, resume)
  approach_b.jsonl  first the wrist to 0.30 m, later the nose to 0.30 m: with
                    the enlarged head h_s the nose stops the robot where the
                    wrist only slowed it (scenario B)
  approach_c.jsonl  the same motion as B for scenario C (thresholds 0.10 m out)

The Nao's left arm moves back and forth in front of the chest (shoulder roll
+-0.25 rad at 0.5 Hz); frames carry its joint values, and the kernel computes
the arm keypoints by forward kinematics. The person is placed relative to the
end effector that the kernel's own chain computes (ssm_chain_forward through
the Python package ssm_kernel, on scenario_a.json's chain), so the arm's
geometry and the keypoint names have one home (adapters/robots, adapters/model).
Needs the installed package: PYTHONPATH=PREFIX/lib/python3/dist-packages.
Usage: make_scripted.py OUTDIR"""
import json
import math
import os
import sys

import ssm_kernel

CELL = ssm_kernel.load_cell(os.path.join(os.path.dirname(os.path.abspath(__file__)), "scenario_a.json"))
NAMES = CELL.human_names
JOINTS = CELL.input_joint_names
END_EFFECTOR = CELL.robot_names.index("end_effector")


def robot(t):
    q = [0.5, 0.1 + 0.25 * math.sin(math.pi * t), -1.2, -1.0, 0.0]  # hand swings in front of the chest
    return {n: round(v, 9) for n, v in zip(JOINTS, q)}, [float(v) for v in CELL.keypoints(q)[END_EFFECTOR]]


def body(nose_d, wrist_d, ee):
    """A standing person facing the robot along -x; nose and right wrist at the
    given distances from the end effector (along +x), the rest of the body
    behind them, all keypoints present with confidence 0.9."""
    ex, ey, ez = ee
    torso_x = ex + max(nose_d, 0.45) + 0.10
    kp = {
        "nose": [ex + nose_d, ey, ez + 0.05], "r_eye": [ex + nose_d + 0.02, ey - 0.03, ez + 0.08],
        "l_eye": [ex + nose_d + 0.02, ey + 0.03, ez + 0.08], "r_ear": [ex + nose_d + 0.08, ey - 0.07, ez + 0.06],
        "l_ear": [ex + nose_d + 0.08, ey + 0.07, ez + 0.06], "neck": [torso_x, ey, ez - 0.10],
        "r_shoulder": [torso_x, ey - 0.18, ez - 0.12], "l_shoulder": [torso_x, ey + 0.18, ez - 0.12],
        "l_elbow": [torso_x, ey + 0.22, ez - 0.40], "l_wrist": [torso_x - 0.05, ey + 0.22, ez - 0.62],
        "r_hip": [torso_x, ey - 0.10, ez - 0.60], "l_hip": [torso_x, ey + 0.10, ez - 0.60],
        "r_knee": [torso_x, ey - 0.10, ez - 1.05], "l_knee": [torso_x, ey + 0.10, ez - 1.05],
        "r_ankle": [torso_x, ey - 0.10, ez - 1.45], "l_ankle": [torso_x, ey + 0.10, ez - 1.45],
    }
    wrist = [ex + wrist_d, ey, ez]
    kp["r_wrist"] = wrist
    kp["r_elbow"] = [(wrist[0] + torso_x) / 2 + 0.05, ey - 0.12, ez - 0.05]
    return {n: [round(v, 6) for v in kp[n]] + [0.9] for n in NAMES}


def ramp(t, t0, t1, a, b):
    if t <= t0:
        return a
    if t >= t1:
        return b
    return a + (b - a) * (t - t0) / (t1 - t0)


def wrist_then_leave(t):
    d = ramp(t, 1.0, 6.0, 1.0, 0.15) if t < 7.0 else ramp(t, 7.0, 11.0, 0.15, 1.0)
    return 0.80, d


def wrist_then_nose(t):
    wrist = ramp(t, 1.0, 4.0, 1.0, 0.30) if t < 5.0 else ramp(t, 5.0, 7.0, 0.30, 1.0)
    nose = 0.80 if t < 8.0 else (ramp(t, 8.0, 11.0, 0.80, 0.30) if t < 12.0 else ramp(t, 12.0, 14.0, 0.30, 0.80))
    return nose, wrist


def write(path, script, duration):
    with open(path, "w") as f:
        n = int(round(duration * 10))
        for k in range(n + 1):
            t = round(k * 0.1, 3)
            joints, ee = robot(t)
            nose, wrist = script(t)
            frame = {"t": t, "persons": [{"keypoints": body(nose, wrist, ee)}],
                     "robot": {"t": t, "joints": joints}}
            f.write(json.dumps(frame, separators=(",", ":")) + "\n")


def main(out):
    os.makedirs(out, exist_ok=True)
    write(os.path.join(out, "approach_a.jsonl"), wrist_then_leave, 12.0)
    write(os.path.join(out, "approach_b.jsonl"), wrist_then_nose, 15.0)
    write(os.path.join(out, "approach_c.jsonl"), wrist_then_nose, 15.0)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__)))
