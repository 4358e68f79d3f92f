#!/usr/bin/env python3
"""NAOqi bridge: the robot side of `ssm monitor` for a real Nao.

Reads decision lines (the `ssm monitor` output, one JSON object a line) on
standard input and drives the left arm through ALMotion; after every decision
it writes one joint line, {"t": s, "joints": {"LShoulderPitch": rad, ...}},
read from the encoders (getAngles(names, useSensors=True)), which is the
protocol `ssm monitor` reads in robot.joints frames (and the simulated Nao's).

  speed > 0   the arm keeps moving back and forth in front of the chest
              (setAngles, non-blocking, fractionMaxSpeed = base * speed)
  speed == 0  stop: command the current sensed angles (how a Nao arm is
              halted: stopMove() stops walking only) and do not advance
  anything the bridge cannot read (bad JSON, unknown mode, missing speed)
              is treated as a stop

Run on a machine with the NAOqi Python SDK (qi), not available here:
  ssm monitor cell.json frames.jsonl | naoqi_bridge.py --url tcp://NAO_IP:9559
The message handling is tested without a robot (tests/robots/test_naoqi_bridge.py).
Implements: REQ-ROB-006
SPDX-License-Identifier: Apache-2.0"""
import argparse
import json
import sys
import time

JOINTS = ["LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw"]
# The two ends of the back-and-forth motion (the simulated Nao's reference
# motion at shoulder roll 0.1 -+ 0.25 rad).
WAYPOINTS = [[0.5, -0.15, -1.2, -1.0, 0.0], [0.5, 0.35, -1.2, -1.0, 0.0]]


class Bridge:
    def __init__(self, motion, clock=time.monotonic, base_fraction=0.2, tolerance=0.02):
        self.motion = motion
        self.clock = clock
        self.base_fraction = base_fraction
        self.tolerance = tolerance
        self.target = 1
        self.moving = False

    @staticmethod
    def speed_of(line):
        """The commanded speed fraction of a decision line; 0 for anything unreadable."""
        try:
            d = json.loads(line)
            mode, speed = d["mode"], float(d["speed"])
        except (ValueError, KeyError, TypeError):
            return 0.0
        want = {"STOP": 0.0, "REDUCED": 0.5, "NORMAL": 1.0}.get(mode)
        if want is None or speed != want:
            return 0.0
        return speed

    def handle(self, line):
        """One decision line in, one joint line out."""
        speed = self.speed_of(line)
        sensed = list(self.motion.getAngles(JOINTS, True))
        if speed <= 0.0:
            if self.moving:
                self.motion.setAngles(JOINTS, sensed, 1.0)  # hold the sensed angles
            self.moving = False
        else:
            goal = WAYPOINTS[self.target]
            if max(abs(a - b) for a, b in zip(sensed, goal)) < self.tolerance:
                self.target = 1 - self.target
                goal = WAYPOINTS[self.target]
            self.motion.setAngles(JOINTS, goal, self.base_fraction * speed)
            self.moving = True
        return json.dumps({"t": self.clock(), "joints": dict(zip(JOINTS, self.motion.getAngles(JOINTS, True)))})


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--url", required=True, help="tcp://NAO_IP:9559")
    ap.add_argument("--fraction", type=float, default=0.2, help="fractionMaxSpeed at full speed (default 0.2)")
    a = ap.parse_args()
    try:
        import qi  # the NAOqi Python SDK; not a Debian package
    except ImportError:
        sys.exit("naoqi_bridge: the NAOqi Python SDK (qi) is not installed")
    session = qi.Session()
    session.connect(a.url)
    motion = session.service("ALMotion")
    motion.setStiffnesses("LArm", 1.0)
    bridge = Bridge(motion, base_fraction=a.fraction)
    for line in sys.stdin:
        print(bridge.handle(line), flush=True)
    bridge.handle("")  # end of input: stop


if __name__ == "__main__":
    main()
