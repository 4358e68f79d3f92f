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

On the safety channel (spec/channel.md, REQ-CHN-013) it is instead the robot
side of `ssm monitor --listen`, as `ssm robot` is for the simulated arm: each
decision datagram goes through the kernel's receiving check (the ssm_kernel
package over libssm_kernel.so), the arm moves only on what the kernel's
ssm_channel_decision gives (STOP on any fault, and when no valid decision
came within --timeout-ms), and every period the sensed joint values go back
to the monitor as a checked JOINTS message:
  ssm monitor cell.json --listen udp:127.0.0.1:7001 --decisions-to udp:127.0.0.1:7002 &
  naoqi_bridge.py --url tcp://NAO_IP:9559 --cell cell.json \
      --listen udp:127.0.0.1:7002 --monitor udp:127.0.0.1:7001
With --joints-to ADDR the sensed values also go to `ssm perceive --source
folder:DIR --listen-joints ADDR` (REQ-CHN-015), a JOINTS stream of their own
(robot to perception), for the folder source's robot mask.
The channel is loopback only (one host, one clock, ASM-13): the bridge runs on
the machine of the monitor, NAOqi's own connection reaches the robot.

Run on a machine with the NAOqi Python SDK (qi), not available here:
  ssm monitor cell.json frames.jsonl | naoqi_bridge.py --url tcp://NAO_IP:9559
The message handling is tested without a robot (tests/robots/test_naoqi_bridge.py;
on the channel tests/python/test_naoqi_channel.py, against `ssm monitor --listen`).
Implements: REQ-ROB-006, REQ-CHN-013, REQ-CHN-015
SPDX-License-Identifier: Apache-2.0"""
import argparse
import ipaddress
import json
import os
import signal
import socket
import stat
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
        self.apply(self.speed_of(line))
        return json.dumps({"t": self.clock(), "joints": dict(zip(JOINTS, self.motion.getAngles(JOINTS, True)))})

    def apply(self, speed):
        """Drives the arm at this speed fraction (0: hold the sensed angles)."""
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


def parse_address(text):
    """(family, address) of udp:127.x.y.z:PORT (loopback only) or unix:PATH, as `ssm` reads them."""
    if text.startswith("unix:") and len(text) > 5:
        return socket.AF_UNIX, text[5:]
    if text.startswith("udp:"):
        host, _, port = text[4:].rpartition(":")
        try:
            ip = ipaddress.IPv4Address(host)
            number = int(port)
        except ValueError:
            ip, number = None, 0
        if ip is not None and ip.is_loopback and 0 < number < 65536:
            return socket.AF_INET, (host, number)
    raise ValueError("%r: expected udp:127.x.y.z:PORT (loopback only) or unix:PATH" % text)


def same_address(a, b):
    """Whether two address texts name one socket, as `ssm` compares them: the same IPv4 address
    and port (udp:127.0.0.1:5000 and udp:127.0.0.1:05000 are one), or Unix paths the file system
    resolves to one file (unix:./a and unix:a)."""
    (fa, xa), (fb, xb) = parse_address(a), parse_address(b)
    if fa != fb:
        return False
    if fa == socket.AF_INET:
        return ipaddress.IPv4Address(xa[0]) == ipaddress.IPv4Address(xb[0]) and xa[1] == xb[1]
    return os.path.realpath(xa) == os.path.realpath(xb)


def bind(text):
    """A datagram socket bound at the address; a Unix path is replaced only when it is a socket."""
    family, addr = parse_address(text)
    if family == socket.AF_UNIX and os.path.lexists(addr):
        if not stat.S_ISSOCK(os.lstat(addr).st_mode):
            raise ValueError("%s: exists and is not a socket: not replaced" % addr)
        os.unlink(addr)
    s = socket.socket(family, socket.SOCK_DGRAM)
    s.bind(addr)
    s.setblocking(False)
    return s


class ChannelBridge:
    """The bridge on the safety channel (REQ-CHN-013, spec/channel.md): the robot side of
    `ssm monitor --listen`, as `ssm robot` is for the simulated arm. Every period it passes each
    datagram that arrived through the kernel's receiving check (ssm_kernel.ChannelReceiver, the
    C API's ssm_channel_receive), drives the arm with what the kernel's ssm_channel_decision
    gives (STOP on any fault, and when no valid decision came within the timeout), and sends the
    sensed joint values to the monitor as a checked JOINTS message."""

    MAX_DATAGRAMS = 64  # per period: the loop is bounded

    def __init__(self, motion, cell, sock, monitor, kernel, clock_ns=time.monotonic_ns, base_fraction=0.2,
                 max_delay_s=0.05, timeout_s=None, joints_to=None):
        if sorted(cell.input_joint_names) != sorted(JOINTS):
            raise ValueError("%s: the cell's joints %s are not the Nao left arm's %s" % (
                cell.path, ", ".join(cell.input_joint_names), ", ".join(JOINTS)))
        self.arm = Bridge(motion, base_fraction=base_fraction)
        self.cell, self.sock, self.monitor, self.k, self.clock_ns = cell, sock, monitor, kernel, clock_ns
        # As `ssm robot`: by default no valid decision for longer than the cell's smaller data age stops.
        c = cell.config
        self.timeout_s = min(c.max_human_age_s, c.max_robot_age_s) if timeout_s is None else timeout_s
        timeout_s = self.timeout_s
        self.rx = kernel.ChannelReceiver(kernel.DECISION, kernel.MONITOR_ID, kernel.ROBOT_ID, 0,
                                         max_delay_s=max_delay_s, timeout_s=timeout_s, hold_s=cell.config.hold_s,
                                         now_ns=clock_ns())
        n = cell.joint_input([0.0] * len(JOINTS), 0).n_joints
        self.tx = kernel.ChannelSender(kernel.JOINTS, kernel.ROBOT_ID, kernel.MONITOR_ID, n,
                                       max_delay_s=max_delay_s, timeout_s=timeout_s)
        # --joints-to (REQ-CHN-015): the same sensed values to `ssm perceive --listen-joints`, for
        # the folder source's robot mask; a JOINTS stream of its own, robot to perception.
        self.sent, self.not_sent = 0, 0  # joint messages to the monitor; not_sent: the socket refused them
        self.joints_to, self.ptx, self.perception_sent, self.perception_not_sent = joints_to, None, 0, 0
        if joints_to is not None:
            self.psock = socket.socket(joints_to[0], socket.SOCK_DGRAM)
            self.psock.setblocking(False)
            self.ptx = kernel.ChannelSender(kernel.JOINTS, kernel.ROBOT_ID, kernel.PERCEPTION_ID, n,
                                            max_delay_s=max_delay_s, timeout_s=timeout_s)

    def tick(self):
        """One period: receive, decide, drive, report. Returns (decision, channel faults taken)."""
        for _ in range(self.MAX_DATAGRAMS):
            try:
                data = self.sock.recv(self.k.MSG_MAX_BYTES + 1)  # one more: an over-long one is refused
            except (BlockingIOError, InterruptedError):
                break
            self.rx.receive(data, self.clock_ns())
        d, faults = self.rx.decision(self.clock_ns(), self.cell)
        self.arm.apply(0.0 if d.mode == "STOP" else min(1.0, max(0.0, d.speed_fraction)))
        self.send_joints()
        return d, faults

    def send_joints(self):
        sensed = dict(zip(JOINTS, self.arm.motion.getAngles(JOINTS, True)))
        now = self.clock_ns()
        joints = self.cell.joint_input([sensed[n] for n in self.cell.input_joint_names], now)
        self.sent += 1
        try:
            self.sock.sendto(self.tx.send_joints(joints, self.clock_ns()), self.monitor)
        except OSError:
            self.not_sent += 1  # the monitor is not there: it finds the loss, and its silence stops the arm here
        if self.ptx is not None:
            self.perception_sent += 1
            try:
                self.psock.sendto(self.ptx.send_joints(joints, self.clock_ns()), self.joints_to[1])
            except OSError:
                self.perception_not_sent += 1  # perception then lifts unmasked: nothing else depends on it

    def run(self, period_s=0.01, duration_s=0.0, out=sys.stdout, should_stop=lambda: False):
        """Ticks every period until should_stop() (or duration_s > 0 has passed); writes a line per new
        mode or set of faults, and at the end holds the arm: {"problem": "robot side stopped"}, with the
        joint messages sent and those the socket refused (as `ssm robot --stats` counts them)."""
        start = time.monotonic()
        seen = None
        nxt = start
        try:
            while not should_stop() and (duration_s <= 0 or time.monotonic() - start < duration_s):
                d, faults = self.tick()
                if (d.mode, faults) != seen:
                    seen = (d.mode, faults)
                    out.write(json.dumps({"t_ns": self.clock_ns(), "mode": d.mode, "speed": d.speed_fraction,
                                          "faults": list(d.faults), "channel": list(faults)}) + "\n")
                    out.flush()
                nxt += period_s
                time.sleep(max(0.0, nxt - time.monotonic()))
        finally:
            self.arm.apply(0.0)  # also when a NAOqi call failed: one more try to hold the arm
        end = {"t_ns": self.clock_ns(), "problem": "robot side stopped", "speed": 0.0,
               "joint_messages": {"sent": self.sent, "not_sent": self.not_sent}}
        if self.ptx is not None:
            end["joint_messages_to_perception"] = {"sent": self.perception_sent, "not_sent": self.perception_not_sent}
        out.write(json.dumps(end) + "\n")
        out.flush()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--url", required=True, help="tcp://NAO_IP:9559")
    ap.add_argument("--fraction", type=float, default=0.2, help="fractionMaxSpeed at full speed (default 0.2)")
    ap.add_argument("--cell", help="the cell configuration (on the channel: its joints and hold)")
    ap.add_argument("--listen", help="on the safety channel: receive decisions here (udp:127.x.y.z:PORT or unix:PATH)")
    ap.add_argument("--monitor", help="on the safety channel: the monitor's --listen address, for the joint messages")
    ap.add_argument("--joints-to", help="on the safety channel: also send the sensed joint values here, for "
                    "`ssm perceive --listen-joints` (the folder source's robot mask)")
    ap.add_argument("--period-ms", type=int, default=10, help="the loop period on the channel (default 10)")
    ap.add_argument("--max-delay-ms", type=int, default=50, help="a decision sent longer ago is STALE (default 50)")
    ap.add_argument("--timeout-ms", type=int,
                    help="no valid decision for longer: the arm stops (default: the cell's smaller data age)")
    a = ap.parse_args()
    channel = [x is not None for x in (a.cell, a.listen, a.monitor)]
    if any(channel) and not all(channel):
        ap.error("--cell, --listen and --monitor go together (the safety channel)")
    if a.joints_to is not None and not all(channel):
        ap.error("--joints-to needs the safety channel (--cell, --listen and --monitor)")
    if all(channel):  # the cell and the socket before the robot: a refusal leaves the arm untouched
        import ssm_kernel  # the kernel's C API (PYTHONPATH: the installed package)
        try:
            cell = ssm_kernel.load_cell(a.cell)
            _, monitor_addr = parse_address(a.monitor)
            joints_to = None if a.joints_to is None else parse_address(a.joints_to)
            if joints_to is not None and any(same_address(a.joints_to, x) for x in (a.listen, a.monitor)):
                raise ValueError("--joints-to %s is also --listen or --monitor: it needs an address of its own"
                                 % a.joints_to)
            sock = bind(a.listen)
        except (ssm_kernel.SsmError, ValueError, OSError) as e:
            sys.exit("naoqi_bridge: %s" % e)
    try:
        import qi  # the NAOqi Python SDK; not a Debian package
    except ImportError:
        sys.exit("naoqi_bridge: the NAOqi Python SDK (qi) is not installed")
    session = qi.Session()
    session.connect(a.url)
    motion = session.service("ALMotion")
    motion.setStiffnesses("LArm", 1.0)
    if all(channel):
        stop = []
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, lambda *_: stop.append(1))
        bridge = ChannelBridge(motion, cell, sock, monitor_addr, ssm_kernel, base_fraction=a.fraction,
                               max_delay_s=a.max_delay_ms / 1000.0,
                               timeout_s=None if a.timeout_ms is None else a.timeout_ms / 1000.0,
                               joints_to=joints_to)
        bridge.run(period_s=a.period_ms / 1000.0, should_stop=lambda: bool(stop))
        return
    bridge = Bridge(motion, base_fraction=a.fraction)
    for line in sys.stdin:
        print(bridge.handle(line), flush=True)
    bridge.handle("")  # end of input: stop


if __name__ == "__main__":
    main()
