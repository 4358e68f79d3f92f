#!/usr/bin/env python3
"""Tests of the NAOqi bridge's message handling without a robot: a fake
ALMotion (motors move towards the commanded angles at fractionMaxSpeed), and
the bridge's joint lines fed back into `ssm monitor` as robot.joints frames.
Verifies: REQ-ROB-006
Usage: test_naoqi_bridge.py SSM_BINARY CONFIG"""
import json
import os
import subprocess
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "adapters", "robots", "naoqi_bridge"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import naoqi_bridge as nb  # noqa: E402
from fake_motion import FakeMotion  # noqa: E402

SSM, CONFIG = sys.argv[1], sys.argv[2]


def decision(mode):
    return json.dumps({"t": 0.0, "mode": mode, "speed": {"STOP": 0, "REDUCED": 0.5, "NORMAL": 1}[mode]})


class BridgeTest(unittest.TestCase):
    def run_lines(self, modes, dt=0.02):
        m = FakeMotion()
        clock = iter(range(10000))
        b = nb.Bridge(m, clock=lambda: next(clock) * dt)
        out = []
        for mode in modes:
            line = decision(mode) if mode in ("STOP", "REDUCED", "NORMAL") else mode
            out.append(json.loads(b.handle(line)))
            m.tick(dt)
        return m, out

    def test_normal_moves_back_and_forth(self):
        m, out = self.run_lines(["NORMAL"] * 200)
        rolls = [o["joints"]["LShoulderRoll"] for o in out]
        self.assertGreater(max(rolls), 0.33)
        self.assertLess(min(rolls), -0.13)
        self.assertTrue(all(f == 0.2 for _, f in m.calls))

    def test_reduced_halves_the_fraction(self):
        m, _ = self.run_lines(["REDUCED"] * 5)
        self.assertTrue(all(abs(f - 0.1) < 1e-12 for _, f in m.calls))

    def test_stop_holds_the_sensed_angles(self):
        m, out = self.run_lines(["NORMAL"] * 10 + ["STOP"] * 20)
        held = m.calls[-1][0]
        self.assertEqual(out[10]["joints"], dict(zip(nb.JOINTS, held)))  # the angles sensed at the STOP
        self.assertEqual(out[-1]["joints"], out[11]["joints"])  # and nothing moves afterwards
        self.assertEqual(1.0, m.calls[-1][1])

    def test_unreadable_lines_stop(self):
        for bad in ['{"mode": "NORMAL"}', "not json", '{"mode": "FAST", "speed": 1}', '{"mode": "NORMAL", "speed": 0.5}', ""]:
            m, out = self.run_lines(["NORMAL"] * 5 + [bad] + ["STOP"] * 3)
            self.assertEqual(out[5]["joints"], out[-1]["joints"], bad)

    def test_joint_lines_are_ssm_monitor_robot_frames(self):
        _, out = self.run_lines(["NORMAL"] * 30)
        person = {"keypoints": {"nose": [2.0, 0.0, 0.3, 0.9], "neck": [2.0, 0.0, 0.2, 0.9]}}
        frames = [json.dumps({"t": 1.0 + k * 0.02, "persons": [person],
                              "robot": {"t": 1.0 + k * 0.02, "joints": o["joints"]}}) for k, o in enumerate(out)]
        r = subprocess.run([SSM, "monitor", CONFIG], input="\n".join(frames) + "\n", capture_output=True, text=True)
        self.assertEqual(0, r.returncode, r.stderr)
        decisions = [json.loads(l) for l in r.stdout.splitlines()]
        self.assertEqual(len(frames) + 1, len(decisions))  # the last: STOP at the end of input
        self.assertEqual("end of input", decisions.pop().get("problem"))
        for d in decisions:
            self.assertNotIn("FRAME", d["faults"], d)
            self.assertNotIn("JOINT", d["faults"], d)


if __name__ == "__main__":
    res = unittest.main(argv=[sys.argv[0], "-v"], exit=False).result
    n, f = res.testsRun, len(res.failures) + len(res.errors)
    print(f"naoqi bridge: {n - f} passed, {f} failed")
    sys.exit(1 if f else 0)
