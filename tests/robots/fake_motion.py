"""A fake ALMotion for the NAOqi bridge's tests: five motors move towards the
commanded angles at fractionMaxSpeed times MAX_SPEED; every setAngles call is
recorded. SPDX-License-Identifier: Apache-2.0"""
import threading

from naoqi_bridge import JOINTS  # the importer puts adapters/robots/naoqi_bridge on sys.path
MAX_SPEED = 8.0  # rad/s at fractionMaxSpeed 1


class FakeMotion:
    def __init__(self):
        self.q = [0.5, 0.1, -1.2, -1.0, 0.0]
        self.goal = list(self.q)
        self.fraction = 0.0
        self.calls = []
        self.lock = threading.Lock()

    def tick(self, dt):
        with self.lock:
            for k in range(5):
                step = MAX_SPEED * self.fraction * dt
                d = self.goal[k] - self.q[k]
                self.q[k] += max(-step, min(step, d))

    def getAngles(self, names, use_sensors):
        assert names == JOINTS and use_sensors is True
        with self.lock:
            return list(self.q)

    def setAngles(self, names, angles, fraction):
        assert names == JOINTS and 0.0 < fraction <= 1.0
        with self.lock:
            self.calls.append((list(angles), fraction))
            self.goal, self.fraction = list(angles), fraction
