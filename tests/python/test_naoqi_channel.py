"""The NAOqi bridge on the safety channel, without a robot: a fake ALMotion
driven in real time by naoqi_bridge.ChannelBridge (the installed ssm_kernel
package: the kernel's receiving check and robot side), against the installed
`ssm monitor --listen` fed by `ssm perceive --source sim` (scenario A's wrist
approach at 5 fps). Checked:
- the monitor accepts the bridge's JOINTS messages (no robot-channel fault
  once the loop runs), and the bridge gets NORMAL, REDUCED and STOP from it;
- the arm moves at 0.2 x the decision's speed fraction and is held while the
  applied decision is STOP;
- a forged datagram (a truncated one, one with a flipped bit, a replayed copy)
  stops the arm at the period it arrives, with the CHANNEL fault;
- SIGKILL of the monitor while the arm moves: it is stopped within the
  timeout (the cell's data age, 0.5 s) and two periods, and does not move again.
Run by tests/install/test_install_python.sh (see test_ssm_kernel.py).
Verifies: REQ-CHN-013
SPDX-License-Identifier: Apache-2.0
"""
import io
import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import ssm_kernel

SRC = pathlib.Path(os.environ.get("SSM_SOURCE", pathlib.Path(__file__).resolve().parents[2]))
SSM = os.environ["SSM_BIN"]
CELL = SRC / "examples/paper/scenario_a.json"
sys.path.insert(0, str(SRC / "adapters/robots/naoqi_bridge"))
sys.path.insert(0, str(SRC / "tests/robots"))
import naoqi_bridge as nb  # noqa: E402
from fake_motion import FakeMotion  # noqa: E402

PERIOD = 0.01
TIMEOUT = 0.5  # the bridge's default: the cell's smaller data age (scenario A: 0.5 s)


class Recorder:
    """Ticks the bridge every period in real time, moves the fake arm, records each tick."""

    def __init__(self, bridge, motion):
        self.bridge, self.motion, self.ticks = bridge, motion, []

    def run_until(self, done, limit_s):
        start = last = time.monotonic()
        while not done() and time.monotonic() - start < limit_s:
            d, faults = self.bridge.tick()
            now = time.monotonic()
            self.motion.tick(now - last)
            last = now
            self.ticks.append({"t": now, "mode": d.mode, "speed": d.speed_fraction, "faults": d.faults,
                               "channel": faults, "calls": len(self.motion.calls), "q": list(self.motion.q)})
            time.sleep(max(0.0, PERIOD - (time.monotonic() - now)))


def test_the_bridge_closes_the_loop_through_the_monitor_and_stops_on_every_fault(tmp_path):
    mon_sock, bridge_sock = f"unix:{tmp_path}/monitor.sock", f"unix:{tmp_path}/bridge.sock"
    cell = ssm_kernel.load_cell(CELL)
    motion = FakeMotion()
    sock = nb.bind(bridge_sock)
    _, mon_addr = nb.parse_address(mon_sock)
    bridge = nb.ChannelBridge(motion, cell, sock, mon_addr, ssm_kernel)
    assert bridge.timeout_s == TIMEOUT
    monitor = subprocess.Popen([SSM, "monitor", str(CELL), "--listen", mon_sock, "--decisions-to", bridge_sock],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    perceive = None
    try:
        while not os.path.exists(f"{tmp_path}/monitor.sock") and monitor.poll() is None:
            time.sleep(0.01)
        rec = Recorder(bridge, motion)
        rec.run_until(lambda: False, 0.5)  # the joint stream starts before the frames
        perceive = subprocess.Popen([SSM, "perceive", str(CELL), "--source", "sim", "--script", "wrist", "--fps", "5",
                                     "--to", mon_sock],
                                    stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        # Forged datagrams once the arm runs (a truncated one, a flipped bit, a replayed copy): each
        # must stop it at the period it arrives.
        forged = []
        moving = lambda: rec.ticks[-1]["mode"] != "STOP" and rec.ticks[-1]["speed"] > 0  # noqa: E731
        for bad in (lambda m: m[:40], lambda m: m[:60] + bytes([m[60] ^ 0x10]) + m[61:], lambda m: m):
            rec.run_until(moving, 30)
            real = tap_decision(bridge)
            out_sock = nb.socket.socket(nb.socket.AF_UNIX, nb.socket.SOCK_DGRAM)
            out_sock.sendto(bad(real), f"{tmp_path}/bridge.sock")
            forged.append(len(rec.ticks))
            rec.run_until(lambda: False, 0.1)
        # The approach: REDUCED and STOP, then the arm moves again and the monitor is killed.
        seen = lambda m: any(t["mode"] == m for t in rec.ticks[forged[-1]:])  # noqa: E731
        rec.run_until(lambda: seen("REDUCED") and seen("STOP") and moving(), 30)
        assert moving(), "the arm did not move again after the approach"
        kill_at = time.monotonic()
        monitor.send_signal(signal.SIGKILL)
        rec.run_until(lambda: False, TIMEOUT + 1.0)
    finally:
        for p in (perceive, monitor):
            if p is not None and p.poll() is None:
                p.kill()
        out, err = monitor.communicate()
    ticks = rec.ticks
    modes = {t["mode"] for t in ticks}
    assert {"NORMAL", "REDUCED", "STOP"} <= modes, modes
    # The monitor accepted the joint messages: after its first steps, no robot-channel fault.
    lines = [json.loads(x) for x in out.splitlines() if x.strip()]
    stepped = [x for x in lines if "channel" in x]
    assert len(stepped) > 20, err[-2000:]
    late = [x for x in stepped[5:] if x["channel"]["robot"]]
    assert not late, late[:3]
    # Speed: on every moving tick the arm's last command is 0.2 x the decision's speed fraction;
    # a STOP tick commands nothing but, once, the sensed angles at fractionMaxSpeed 1.
    for t, prev in zip(ticks[1:], ticks):
        if t["mode"] == "STOP":
            assert t["calls"] == prev["calls"] or (t["calls"] == prev["calls"] + 1 and
                                                   motion.calls[t["calls"] - 1][1] == 1.0), t
        else:
            assert abs(motion.calls[t["calls"] - 1][1] - 0.2 * t["speed"]) < 1e-12, t
    # Each forged datagram: STOP with CHANNEL at the tick it arrived.
    for at in forged:
        t = ticks[at]
        assert t["mode"] == "STOP" and "CHANNEL" in t["faults"] and t["channel"], t
    # The kernel named each forgery: a truncated one, a flipped bit, a replayed copy.
    counts = bridge.rx.counts()
    assert counts["WRONG_LENGTH"] >= 1 and counts["CORRUPT"] >= 1 and counts["REPEATED"] >= 1, counts
    # The monitor killed: STOP within the timeout and two periods, and the arm still from then on.
    after = [t for t in ticks if t["t"] >= kill_at]
    first_stop = next(t for t in after if t["mode"] == "STOP" and "TIMEOUT" in t["channel"])
    assert first_stop["t"] - kill_at <= TIMEOUT + 2 * PERIOD + 0.05, first_stop["t"] - kill_at
    held = [t for t in after if t["t"] > first_stop["t"] + 0.1]
    assert held and all(t["q"] == held[0]["q"] and t["mode"] == "STOP" for t in held)
    # The bridge's own loop (as naoqi_bridge.py runs it): a line per change, the arm held at the end.
    log = io.StringIO()
    bridge.run(duration_s=0.1, out=log)
    end = [json.loads(x) for x in log.getvalue().splitlines()]
    assert end[0]["mode"] == "STOP" and end[-1]["problem"] == "robot side stopped", end
    # Its joint messages since the monitor died were refused by the socket, and counted so.
    jm = end[-1]["joint_messages"]
    assert 0 < jm["not_sent"] < jm["sent"] == bridge.sent, jm
    print(f"naoqi channel: {len(ticks)} ticks, modes {sorted(modes)}, {len(stepped)} monitor steps, "
          f"stopped {first_stop['t'] - kill_at:.3f} s after the monitor was killed")


def tap_decision(bridge):
    """One real decision datagram: read from the bridge's socket (the bridge checks it too)."""
    deadline = time.monotonic() + 1.0
    while time.monotonic() < deadline:
        try:
            data = bridge.sock.recv(ssm_kernel.MSG_MAX_BYTES + 1)
        except BlockingIOError:
            time.sleep(0.002)
            continue
        bridge.rx.receive(data, time.monotonic_ns())
        return data
    raise AssertionError("no decision within 1 s")


def test_the_bridge_sends_its_joint_values_to_perception_on_a_stream_of_its_own(tmp_path):
    """--joints-to (REQ-CHN-015): every period the sensed values also go to perception, a JOINTS
    stream robot -> perception that the kernel's receiver for it accepts (and the monitor's refuses
    as WRONG_DESTINATION); a perception that is not there is counted, and nothing else changes.
    Verifies: REQ-CHN-015"""
    cell = ssm_kernel.load_cell(CELL)
    perception = nb.bind(f"unix:{tmp_path}/perception.sock")
    _, mon_addr = nb.parse_address(f"unix:{tmp_path}/no_monitor.sock")
    bridge = nb.ChannelBridge(FakeMotion(), cell, nb.bind(f"unix:{tmp_path}/bridge.sock"), mon_addr, ssm_kernel,
                              joints_to=nb.parse_address(f"unix:{tmp_path}/perception.sock"))
    n = cell.joint_input([0.0] * len(nb.JOINTS), 0).n_joints
    ours = ssm_kernel.ChannelReceiver(ssm_kernel.JOINTS, ssm_kernel.ROBOT_ID, ssm_kernel.PERCEPTION_ID, n,
                                      max_delay_s=0.05, timeout_s=0.5, now_ns=time.monotonic_ns())
    monitors = ssm_kernel.ChannelReceiver(ssm_kernel.JOINTS, ssm_kernel.ROBOT_ID, ssm_kernel.MONITOR_ID, n,
                                          max_delay_s=0.05, timeout_s=0.5, now_ns=time.monotonic_ns())
    results = []
    for _ in range(5):
        bridge.tick()
        data = perception.recv(ssm_kernel.MSG_MAX_BYTES + 1)
        results.append((ours.receive(data, time.monotonic_ns()), monitors.receive(data, time.monotonic_ns())))
    assert results == [(None, "WRONG_DESTINATION")] * 5, results
    assert bridge.perception_not_sent == 0
    perception.close()
    os.unlink(f"{tmp_path}/perception.sock")
    bridge.tick()
    assert bridge.perception_not_sent == 1
    # No monitor at all: every joint message to it was refused, and counted.
    assert (bridge.sent, bridge.not_sent, bridge.perception_sent) == (6, 6, 6)


def test_the_bridge_refuses_a_perception_address_that_is_another_of_its_own(tmp_path):
    """--joints-to must be an address of its own, and needs the safety channel (REQ-CHN-015): both are
    refused before NAOqi is reached. Verifies: REQ-CHN-015"""
    bridge = str(SRC / "adapters/robots/naoqi_bridge/naoqi_bridge.py")
    listen, monitor = f"unix:{tmp_path}/bridge.sock", f"unix:{tmp_path}/monitor.sock"
    same = subprocess.run([sys.executable, bridge, "--url", "tcp://127.0.0.1:9559", "--cell", str(CELL), "--listen",
                           listen, "--monitor", monitor, "--joints-to", monitor], capture_output=True, text=True)
    assert same.returncode == 1 and f"--joints-to {monitor} is also --listen or --monitor" in same.stderr, same.stderr
    # The same sockets spelt otherwise: compared as the sockets they name, not as text.
    for args, spelt in ((["--listen", listen, "--monitor", monitor], f"unix:{tmp_path}/./bridge.sock"),
                        (["--listen", listen, "--monitor", "udp:127.0.0.1:5000"], "udp:127.0.0.1:05000")):
        again = subprocess.run([sys.executable, bridge, "--url", "tcp://127.0.0.1:9559", "--cell", str(CELL), *args,
                                "--joints-to", spelt], capture_output=True, text=True)
        assert again.returncode == 1 and f"--joints-to {spelt} is also" in again.stderr, again.stderr
    alone = subprocess.run([sys.executable, bridge, "--url", "tcp://127.0.0.1:9559", "--joints-to", monitor],
                           capture_output=True, text=True)
    assert alone.returncode == 2 and "--joints-to needs the safety channel" in alone.stderr, alone.stderr
