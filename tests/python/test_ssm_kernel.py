"""The installed Python package ssm_kernel against the installed `ssm`.

Run by tests/install/test_install_python.sh in a clean interpreter whose only
addition to sys.path is the installed package's folder; SSM_BIN is the
installed `ssm`, SSM_PREFIX the installation prefix, SSM_SOURCE the source tree.
Verifies: REQ-CLI-012, REQ-CLI-013, REQ-KER-072
SPDX-License-Identifier: Apache-2.0
"""
import ctypes
import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import ssm_kernel

SRC = pathlib.Path(os.environ.get("SSM_SOURCE", pathlib.Path(__file__).resolve().parents[2]))
SSM = os.environ["SSM_BIN"]
PREFIX = os.environ["SSM_PREFIX"]
SCENARIO_A = SRC / "examples/paper/scenario_a.json"
SCENARIO_A_REACH = SRC / "examples/paper/scenario_a_reach.json"
APPROACH_A = SRC / "examples/paper/approach_a.jsonl"
PANDA = SRC / "examples/urdf/panda_cell.json"


def run_ssm(*args, **kw):
    return subprocess.run([SSM, *map(str, args)], capture_output=True, text=True, **kw)


def test_the_package_is_the_installed_one():
    assert os.path.realpath(ssm_kernel.__file__).startswith(os.path.realpath(PREFIX) + os.sep)
    assert ssm_kernel.version().startswith("0.")


def test_cell_hash_and_names_as_ssm_loads_them():
    cell = ssm_kernel.load_cell(SCENARIO_A)
    r = run_ssm("matrix", SCENARIO_A, "--format", "json")
    assert r.returncode == 0, r.stderr
    assert "sha256:" + cell.hash in r.stderr
    m = json.loads(r.stdout)
    assert list(cell.human_names) == m["human"]
    assert list(cell.robot_names) == m["robot"]
    got = cell.matrices()
    for key in ("S_g", "S_d", "S_d_red"):
        assert got[key].tolist() == m[key], key  # exact: the same kernel computed both
    assert cell.has_chain and cell.input_joint_names == ("LShoulderPitch", "LShoulderRoll", "LElbowYaw",
                                                         "LElbowRoll", "LWristYaw")
    assert cell.config.n_human == len(cell.human_names)


def test_a_refused_cell_raises_the_message_ssm_prints(tmp_path):
    cfg = json.loads(SCENARIO_A.read_text())
    cfg["separation"]["s_pp"] = 0.1  # unknown key
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(cfg))
    with pytest.raises(ssm_kernel.CellError) as e:
        ssm_kernel.load_cell(bad)
    r = run_ssm("matrix", bad)
    assert r.returncode != 0
    assert str(e.value) in r.stderr
    assert str(bad) in str(e.value) and "s_pp" in str(e.value)
    with pytest.raises(ssm_kernel.CellError, match="no_such.json"):
        ssm_kernel.load_cell(tmp_path / "no_such.json")
    with pytest.raises(ssm_kernel.CellError, match="directory"):
        ssm_kernel.load_cell(tmp_path)


def frame_arrays(frame, cell):
    """A frame line as the arrays Monitor takes (an absent keypoint: missing, confidence 0)."""
    nh = len(cell.human_names)
    persons = frame.get("persons", [])
    pos = np.zeros((len(persons), nh, 3))
    conf = np.zeros((len(persons), nh))
    valid = np.zeros((len(persons), nh), dtype=bool)
    for p, person in enumerate(persons):
        for name, v in person["keypoints"].items():
            i = cell.human_names.index(name)
            pos[p, i], conf[p, i], valid[p, i] = v[:3], v[3], True
    return pos, conf, valid


def decisions(stdout):
    """`ssm monitor`'s decision lines, without the one it writes when the input ends."""
    lines = [json.loads(line) for line in stdout.splitlines()]
    assert lines[-1].get("problem") == "end of input"
    return lines[:-1]


def ns(seconds):
    return int(math.floor(seconds * 1e9 + 0.5))


def test_a_scenario_steps_as_ssm_monitor_steps_it():
    cell = ssm_kernel.load_cell(SCENARIO_A)
    r = run_ssm("monitor", SCENARIO_A, APPROACH_A)
    assert r.returncode in (0, 1), r.stderr
    expected = decisions(r.stdout)
    frames = [json.loads(line) for line in APPROACH_A.read_text().splitlines()]
    assert len(expected) == len(frames) > 100
    mon = ssm_kernel.Monitor(cell)
    modes = set()
    for frame, want in zip(frames, expected):
        pos, conf, valid = frame_arrays(frame, cell)
        t = frame["t"]
        rt = frame["robot"].get("t", t)
        q = [frame["robot"]["joints"][n] for n in cell.input_joint_names]
        d = mon.step_joints(pos, q, confidence=conf, valid=valid, human_ns=ns(t), joints_ns=ns(rt),
                            now_ns=ns(frame.get("now", max(t, rt))))
        assert (d.mode, d.speed_fraction, list(d.faults), list(d.flags)) == (
            want["mode"], want["speed"], want["faults"], want["flags"]), t
        if want.get("pair"):
            p = want["pair"]
            assert d.pair == (p["person"], p["human"], p["robot"]), t
            assert (d.distance_m, d.threshold_m, d.margin_m) == (want["distance"], want["threshold"], want["margin"])
        modes.add(d.mode)
    assert modes == {"STOP", "REDUCED", "NORMAL"}  # the scenario exercises every mode


def test_keypoints_are_the_kernels_forward_kinematics():
    cell = ssm_kernel.load_cell(SCENARIO_A)
    kp = cell.keypoints([0.0, 0.0, 0.0, 0.0, 0.0])
    assert kp.shape == (3, 3)
    # Zero pose of the Nao left arm (domain.md section 5): shoulder at (0, 0.098, 0.100), then
    # 105 + 55.95 + 57.75 mm along x, 15 mm along y, -12.31 mm along z to the end effector.
    ee = kp[cell.robot_names.index("end_effector")]
    assert np.allclose(ee, [0.105 + 0.05595 + 0.05775, 0.098 + 0.015, 0.100 - 0.01231], atol=1e-12)
    with pytest.raises(ValueError, match="4 joint values given"):
        cell.keypoints([0.0] * 4)


def test_the_scripted_approaches_regenerate_byte_for_byte(tmp_path):
    """examples/paper/make_scripted.py places the person by the kernel's chain (one home for the
    Nao geometry); the committed frame files are what it writes today."""
    import sys
    r = subprocess.run([sys.executable, "-s", str(SRC / "examples/paper/make_scripted.py"), str(tmp_path)],
                       capture_output=True, text=True, env=dict(os.environ))
    assert r.returncode == 0, r.stderr
    for name in ("approach_a.jsonl", "approach_b.jsonl", "approach_c.jsonl"):
        assert (tmp_path / name).read_bytes() == (SRC / "examples/paper" / name).read_bytes(), name


def test_a_urdf_cell_with_a_mimic_joint_steps_as_ssm_monitor(tmp_path):
    cell = ssm_kernel.load_cell(PANDA)
    assert cell.has_chain
    j = cell.joint_input([0.0] * len(cell.input_joint_names), 0)
    assert j.n_joints == len(cell.input_joint_names) + 1  # panda_finger_joint2 mimics joint1
    # Inside every limit: the middle of each joint's range, moved by +-0.1 rad.
    mid = {"panda_joint1": 0.0, "panda_joint2": -0.5, "panda_joint3": 0.0, "panda_joint4": -2.0,
           "panda_joint5": 0.0, "panda_joint6": 1.5, "panda_joint7": 0.8, "panda_finger_joint1": 0.02}
    assert sorted(cell.input_joint_names) == sorted(mid)
    lines, inputs = [], []
    person = {n: [3.5 + 0.01 * i, 0.2, 0.3, 0.9] for i, n in enumerate(cell.human_names)}
    for k in range(80):
        t = 0.05 * k
        q = [mid[n] + (0.1 * math.sin(0.2 * k + i) if n != "panda_finger_joint1" else 0.0)
             for i, n in enumerate(cell.input_joint_names)]
        kp = {n: [v[0] - 0.035 * k, v[1], v[2], v[3]] for n, v in person.items()}
        lines.append(json.dumps({"t": t, "persons": [{"keypoints": kp}],
                                 "robot": {"joints": dict(zip(cell.input_joint_names, q))}}))
        inputs.append((t, kp, q))
    frames = tmp_path / "panda.jsonl"
    frames.write_text("\n".join(lines) + "\n")
    r = run_ssm("monitor", PANDA, frames)
    assert r.returncode in (0, 1), r.stderr
    expected = decisions(r.stdout)
    assert len(expected) == len(inputs)
    mon = ssm_kernel.Monitor(cell)
    modes = set()
    for (t, kp, q), want in zip(inputs, expected):
        pos, conf, valid = frame_arrays({"persons": [{"keypoints": kp}]}, cell)
        d = mon.step_joints(pos, q, confidence=conf, valid=valid, human_ns=ns(t), joints_ns=ns(t), now_ns=ns(t))
        assert (d.mode, d.speed_fraction, list(d.faults)) == (want["mode"], want["speed"], want["faults"]), t
        if want.get("pair"):
            assert (d.pair[1:], d.margin_m) == ((want["pair"]["human"], want["pair"]["robot"]), want["margin"]), t
        modes.add(d.mode)
    assert modes == {"STOP", "REDUCED", "NORMAL"}


def test_bad_values_reach_the_kernel_and_stop():
    cell = ssm_kernel.load_cell(SCENARIO_A)
    mon = ssm_kernel.Monitor(cell)
    nh = len(cell.human_names)
    far = np.full((1, nh, 3), 5.0)
    q = [0.5, 0.1, -1.2, -1.0, 0.0]
    d = mon.step_joints(far, q, human_ns=0, joints_ns=0, now_ns=0)
    assert d.faults == ()
    far[0, 3, 1] = float("nan")
    d = mon.step_joints(far, q, human_ns=1, joints_ns=1, now_ns=1)
    assert d.mode == "STOP" and d.speed_fraction == 0.0 and "NONFINITE" in d.faults
    mon.reset()
    far[0, 3, 1] = 5.0
    q[2] = float("inf")
    d = mon.step_joints(far, q, human_ns=2, joints_ns=2, now_ns=2)
    assert d.mode == "STOP" and "JOINT" in d.faults
    mon.reset()
    q[2] = -1.2
    d = mon.step_joints(far, q, human_ns=3, joints_ns=3, now_ns=int(3e9))  # 3 s old data
    assert d.mode == "STOP" and "STALE_HUMAN" in d.faults
    with pytest.raises(ValueError, match="capacity is 8"):
        mon.step_joints(np.zeros((9, nh, 3)), q, human_ns=4, joints_ns=4, now_ns=4)
    with pytest.raises(ValueError, match=r"expected \(P, %d, 3\)" % nh):
        mon.step_joints(np.zeros((1, nh - 1, 3)), q, human_ns=4, joints_ns=4, now_ns=4)
    with pytest.raises(ValueError, match="5 joint values|takes 5"):
        mon.step_joints(far, q[:4], human_ns=4, joints_ns=4, now_ns=4)
    with pytest.raises(ValueError, match="robot.chain|expected"):
        mon.step(far, np.zeros((len(cell.robot_names), 2)), human_ns=4, robot_ns=4, now_ns=4)


def test_person_ids_reach_the_kernel_for_the_reachability_bound():
    cell = ssm_kernel.load_cell(SCENARIO_A_REACH)
    nh = len(cell.human_names)
    wrist = cell.human_names.index("r_wrist")
    q = [0.5, 0.1, -1.2, -1.0, 0.0]
    pos = np.full((1, nh, 3), 2.0)
    pos[0, :, 0] += np.arange(nh) * 0.01
    dropped = np.ones((1, nh), dtype=np.uint32)
    dropped[0, wrist] = 0
    for ids, reach in ((None, False), ([7], True)):
        mon = ssm_kernel.Monitor(cell)
        mon.step_joints(pos, q, human_ns=0, joints_ns=0, now_ns=0, ids=ids)
        d = mon.step_joints(pos, q, human_ns=50_000_000, joints_ns=50_000_000, now_ns=50_000_000, valid=dropped,
                            ids=ids)
        assert ("MISSING_REACH" in d.flags) == reach, d
        assert "MISSING_BOUNDED" in d.flags
    mon = ssm_kernel.Monitor(cell)
    d = mon.step_joints(np.concatenate([pos, pos + 1.0]), q, human_ns=0, joints_ns=0, now_ns=0, ids=[3, 3])
    assert d.mode == "STOP" and "INPUT" in d.faults  # one id for two persons
    for bad in ([-1], [2 ** 32], [1.5], [True]):
        with pytest.raises(ValueError, match=r"ids\[0\]"):
            mon.step_joints(pos, q, human_ns=1, joints_ns=1, now_ns=1, ids=bad)
    with pytest.raises(ValueError, match="1 ids for 2 persons"):
        mon.step_joints(np.concatenate([pos, pos]), q, human_ns=1, joints_ns=1, now_ns=1, ids=[1])


def test_the_layout_check_refuses_a_wrong_mirror():
    class Short(ctypes.Structure):
        _fields_ = [("struct_size", ctypes.c_uint32), ("n_persons", ctypes.c_uint32)]
    with pytest.raises(ImportError, match="bytes in the library"):
        ssm_kernel._check_layout([("ssm_human_input_init", Short)])
    ssm_kernel._check_layout()  # the package's own mirrors pass
