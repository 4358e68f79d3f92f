#!/usr/bin/env python3
"""Fault injection on the safety channel between processes (spec/channel.md).

`ssm monitor CELL --listen` runs as its own process. This script plays the
perception and the robot: it encodes HUMAN and JOINTS messages with its own
implementation of the format (struct and a CRC-32C table of its own, so the
kernel's encoder is not checked against itself) and decodes and checks every
DECISION message the monitor sends back (CRC, ids, sequence). Each round sends
a good frame (the monitor must answer NORMAL: the cell resumes at once, hold 0)
and then injects one fault between the processes:

  corrupt (one bit flipped), truncated (wrong length, resealed), wrong_source,
  wrong_destination, wrong_kind, repeated (the last frame again), reordered
  (an older frame), replayed (a frame from long ago), delayed (sent longer ago
  than the largest delay), lost (a frame never sent: the next one shows the
  gap), corrupt_joints, lost_joints (on the robot's stream);

every one must be answered by a STOP decision on the robot's socket, naming
that fault in the monitor's decision line, from the step the faulty message
itself caused (within half the deadline), before the next round. Silence (the
perception process killed) must give STOP with TIMEOUT within one deadline,
also while the robot's joint messages keep coming (every 10 ms); the
real `ssm robot` must stop within its own deadline when the monitor is killed
(SIGKILL). Counts per kind are printed; none may be missed.
Usage: test_channel_faults.py SSM CELL [ROUNDS]
Verifies: REQ-CHN-009, REQ-CHN-010, REQ-CHN-011
"""
import json
import os
import random
import select
import socket
import struct
import subprocess
import sys
import tempfile
import time

ssm, cell = sys.argv[1:3]
rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 1000
failures = []
rng = random.Random(20261218)

PERCEPTION, MONITOR, ROBOT = 1, 2, 3
HUMAN, JOINTS, DECISION = 1, 2, 3
N_TYPES, N_JOINTS = 18, 5
TIMEOUT_MS, MAX_DELAY_MS = 200, 20


def crc_table():
    t = []
    for n in range(256):
        c = n
        for _ in range(8):
            c = (c >> 1) ^ 0x82F63B78 if c & 1 else c >> 1
        t.append(c)
    return t


TABLE = crc_table()


def crc32c(b):
    c = 0xFFFFFFFF
    for x in b:
        c = TABLE[(c ^ x) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF


assert crc32c(b"123456789") == 0xE3069283


def seal(kind, src, dst, seq, capture, send, payload):
    head = struct.pack("<IHHIIQqqII", 0x434D5353, 1, kind, src, dst, seq, capture, send, len(payload), 0)
    body = head + payload
    return body + struct.pack("<I", crc32c(body))


def reseal(m):
    return m[:-4] + struct.pack("<I", crc32c(m[:-4]))


def human_payload(x):
    p = struct.pack("<II", 1, N_TYPES) + struct.pack("<II", 0, 0)
    for i in range(N_TYPES):
        p += struct.pack("<ddddII", x, 2.0 + 0.01 * i, 1.0, 0.9, 1, 0)
    return p


JOINT_PAYLOAD = struct.pack("<II", N_JOINTS, 0) + struct.pack("<5d", 0.2, 0.1, -0.5, -0.6, 0.0)
now_ns = time.monotonic_ns


class Stream:
    def __init__(self, kind, src, dst, payload):
        self.kind, self.src, self.dst, self.payload, self.seq, self.sent = kind, src, dst, payload, 0, []

    def next(self):
        self.seq += 1
        t = now_ns()
        m = seal(self.kind, self.src, self.dst, self.seq, t, t, self.payload)
        self.sent.append(m)
        return m


def decode_decision(m, expect_seq):
    """The robot side's own check of a DECISION message; returns (mode, speed) or a problem."""
    if len(m) != 48 + 72 + 4 or crc32c(m[:-4]) != struct.unpack("<I", m[-4:])[0]:
        return None, "bad length or CRC"
    magic, ver, kind, src, dst, seq, cap, send, n, res = struct.unpack("<IHHIIQqqII", m[:48])
    if (magic, ver, kind, src, dst, n, res) != (0x434D5353, 1, DECISION, MONITOR, ROBOT, 72, 0):
        return None, "bad header"
    if seq != expect_seq:
        return None, f"sequence {seq}, expected {expect_seq}"
    mode = struct.unpack("<I", m[48:52])[0]
    speed = struct.unpack("<d", m[72:80])[0]
    return (mode, speed), None


d = tempfile.mkdtemp(prefix="ssm_channel_")
robot_sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
robot_sock.bind(("127.0.0.1", 0))
rport = robot_sock.getsockname()[1]
probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
probe.bind(("127.0.0.1", 0))
mport = probe.getsockname()[1]
probe.close()
mon = subprocess.Popen([ssm, "monitor", cell, "--listen", f"udp:127.0.0.1:{mport}",
                        "--decisions-to", f"udp:127.0.0.1:{rport}", "--timeout", str(TIMEOUT_MS),
                        "--max-delay", str(MAX_DELAY_MS)],
                       stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
dest = ("127.0.0.1", mport)
dseq = 0


class Lines:
    """Lines of a child's output read from the descriptor itself (a buffered
    reader would hide lines it already read from select)."""

    def __init__(self, f):
        self.fd, self.buf = f.fileno(), b""

    def next(self, timeout):
        end = time.monotonic() + timeout
        while b"\n" not in self.buf:
            left = end - time.monotonic()
            r, _, _ = select.select([self.fd], [], [], max(0.0, left))
            if not r:
                return None
            chunk = os.read(self.fd, 65536)
            if not chunk:
                return None
            self.buf += chunk
        line, self.buf = self.buf.split(b"\n", 1)
        return json.loads(line)


mon_lines = Lines(mon.stdout)


def monitor_line(timeout=2.0):
    return mon_lines.next(timeout)


def next_decision(timeout=2.0):
    """The next decision on the robot's socket (checked) and the monitor's line for it."""
    global dseq
    robot_sock.settimeout(timeout)
    try:
        m = robot_sock.recv(20000)
    except (socket.timeout, BlockingIOError):
        return None, None
    dseq += 1
    got, problem = decode_decision(m, dseq)
    if problem:
        failures.append(f"decision {dseq}: {problem}")
        return None, None
    return got, monitor_line()


def drain():
    """Steps the monitor took on its own (deadlines) while the script waited."""
    while True:
        got, line = next_decision(0.0)
        if got is None:
            return


# Wait until the monitor listens: its first deadline step arrives.
got, line = next_decision(5.0)
if got is None:
    print("FAIL: the monitor sent nothing (exit status", mon.poll(), ")")
    sys.exit(1)
human = Stream(HUMAN, PERCEPTION, MONITOR, human_payload(2.5))
joints = Stream(JOINTS, ROBOT, MONITOR, JOINT_PAYLOAD)


def wait_for(pred, timeout=2.0):
    """Decisions until one whose monitor line satisfies pred (others are steps of
    earlier messages, e.g. a joint message after a refused one); (None, None) on timeout."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        got, line = next_decision(max(0.0, end - time.monotonic()))
        if got is None:
            return None, None
        if pred(line):
            return got, line
    return None, None


def good_round():
    out.sendto(joints.next(), dest)  # a joint message that checks does not step the monitor
    m = human.next()
    capture = struct.unpack("<q", m[24:32])[0]
    out.sendto(m, dest)
    # The step on this frame: accepted (its capture time), or refused (a human fault).
    return wait_for(lambda line: line["capture_ns"] == capture or line["channel"]["human"])


def flip(m, first=0):
    b = bytearray(m)
    k = rng.randrange(first * 8, len(b) * 8)
    b[k // 8] ^= 1 << (k % 8)
    return bytes(b)


def with_header(m, offset, fmt, value):
    b = bytearray(m)
    struct.pack_into(fmt, b, offset, value)
    return reseal(bytes(b))


def delayed():
    """The next frame, sent right after the last one but arriving later than the largest delay."""
    sent = now_ns()
    m = human.next()
    time.sleep((MAX_DELAY_MS + 10) * 1e-3)
    b = bytearray(m)
    struct.pack_into("<qq", b, 24, sent, sent)
    return [reseal(bytes(b))]


# Each kind: (the stream whose faults the line names, the fault name, what to send).
KINDS = {
    "corrupt": ("human", "CORRUPT", lambda: [flip(human.next())]),
    "truncated": ("human", "WRONG_LENGTH", lambda: [reseal(human.next()[:-12])]),
    "wrong_source": ("human", "WRONG_SOURCE", lambda: [with_header(human.next(), 8, "<I", 7)]),
    "wrong_destination": ("human", "WRONG_DESTINATION", lambda: [with_header(human.next(), 12, "<I", 7)]),
    "wrong_kind": ("human", "WRONG_KIND", lambda: [with_header(human.next(), 6, "<H", DECISION)]),
    "repeated": ("human", "REPEATED", lambda: [human.sent[-1]]),
    "reordered": ("human", "REORDERED", lambda: [human.sent[-2]]),
    "replayed": ("human", "REORDERED", lambda: [human.sent[max(0, len(human.sent) - 200)]]),
    "delayed": ("human", "STALE", lambda: delayed()),
    "lost": ("human", "LOST", lambda: [(human.next(), human.next())[1]]),
    # (not in the kind field: a joint message read as another kind goes to the frames' check)
    "corrupt_joints": ("robot", "CORRUPT", lambda: [flip(joints.next(), first=8)]),
    "lost_joints": ("robot", "LOST", lambda: [(joints.next(), joints.next())[1]]),
}
counts = {k: 0 for k in KINDS}
missed = {k: 0 for k in KINDS}
t_start = time.monotonic()
worst_answer_ms = 0.0
for r in range(rounds):
    # A good round first; then the monitor runs again (NORMAL).
    for _ in range(3):
        got, line = good_round()
        if got and got[0] == 2:
            break
    else:
        failures.append(f"round {r}: the monitor did not return to NORMAL on good frames ({line})")
        break
    kind = list(KINDS)[r % len(KINDS)]
    stream, name, make = KINDS[kind]
    msgs = make()
    sent_at = now_ns()
    for m in msgs:
        out.sendto(m, dest)
    got, line = wait_for(lambda line: line["now_ns"] >= sent_at)
    counts[kind] += 1
    # Answered by the step the faulty message itself caused, not by a later deadline.
    answer_ms = (line["now_ns"] - sent_at) * 1e-6 if line else None
    if answer_ms is not None:
        worst_answer_ms = max(worst_answer_ms, answer_ms)
    if got is None or got[0] != 0 or got[1] != 0.0 or line is None or line["mode"] != "STOP" or \
            name not in line["channel"][stream] or answer_ms > TIMEOUT_MS / 2:
        missed[kind] += 1
        if missed[kind] <= 3:
            failures.append(f"round {r}: {kind}: no STOP naming {name} ({got}, {line})")
inject_s = time.monotonic() - t_start

def wait_sending_joints(pred, timeout):
    """wait_for, with a joint message that checks every 10 ms meanwhile (the robot still talks)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        out.sendto(joints.next(), dest)
        got, line = next_decision(0.01)
        if got is not None and pred(line):
            return got, line
    return None, None


def silences(kind, rounds, wait):
    """After a good frame, silence of the perception: STOP with TIMEOUT within one deadline."""
    late = 0
    for r in range(rounds):
        good_round()
        t0 = time.monotonic()
        got, line = wait(lambda line: "TIMEOUT" in line["channel"]["human"], 2.0)
        waited = time.monotonic() - t0
        if got is None or got[0] != 0 or waited > TIMEOUT_MS * 1e-3 + 0.1:
            late += 1
            failures.append(f"{kind} {r}: no STOP with TIMEOUT within {TIMEOUT_MS} ms (+0.1 s): {waited:.3f} s, {line}")
        drain()
    counts[kind], missed[kind] = rounds, late


# The perception process killed; then silent while the robot's joint messages keep coming (they must not
# hold the deadline off).
silences("silence", 20, wait_for)
silences("silence_with_joints", 10, wait_sending_joints)
mon.send_signal(2)
mon.wait(10)

# The monitor killed (SIGKILL) under the real `ssm robot`: the robot stops within its deadline.
mport2 = mport + 1 if mport < 65000 else mport - 1
rport2 = rport + 1 if rport < 65000 else rport - 1
robot_sock.close()
mon2 = subprocess.Popen([ssm, "monitor", cell, "--listen", f"udp:127.0.0.1:{mport2}",
                         "--decisions-to", f"unix:{d}/robot.sock", "--timeout", str(TIMEOUT_MS)],
                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
rob = subprocess.Popen([ssm, "robot", cell, "--listen", f"unix:{d}/robot.sock", "--monitor",
                        f"udp:127.0.0.1:{mport2}", "--timeout", str(TIMEOUT_MS)],
                       stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
rob_lines = Lines(rob.stdout)
human2 = Stream(HUMAN, PERCEPTION, MONITOR, human_payload(2.5))
dest2 = ("127.0.0.1", mport2)
running_at = None
t0 = time.monotonic()
while time.monotonic() - t0 < 10 and running_at is None:
    out.sendto(human2.next(), dest2)
    line = rob_lines.next(0.033)
    if line and line.get("speed") == 1.0:
        running_at = time.monotonic()
if running_at is None:
    failures.append("ssm robot never ran at full speed under the online monitor")
    stopped = None
else:
    for _ in range(5):
        out.sendto(human2.next(), dest2)
        time.sleep(0.033)
    mon2.kill()
    killed = time.monotonic()
    stopped = None
    while time.monotonic() - killed < 3 and stopped is None:
        line = rob_lines.next(0.1)
        if line and line.get("speed") == 0.0:
            stopped = time.monotonic() - killed
    if stopped is None or stopped > TIMEOUT_MS * 1e-3 + 0.1:
        failures.append(f"the monitor killed: ssm robot did not stop within {TIMEOUT_MS} ms (+0.1 s): {stopped}")
counts["monitor_killed"], missed["monitor_killed"] = 1, 0 if stopped is not None and stopped <= TIMEOUT_MS * 1e-3 + 0.1 else 1
rob.send_signal(2)
rob.wait(10)
last = None
while True:
    line = rob_lines.next(0.5)
    if line is None:
        break
    last = line
if not last or last.get("speed") != 0.0 or last.get("problem") != "robot side stopped":
    failures.append(f"ssm robot did not leave the robot stopped: {last}")
mon2.wait(5)

total = sum(counts.values())
print(f"{total} faults injected in {inject_s:.1f} s (+ silences and kills): "
      + ", ".join(f"{k} {counts[k]}" for k in counts) + f"; missed {sum(missed.values())}")
print(f"slowest answer to a faulty message: {worst_answer_ms:.1f} ms after it was sent (limit {TIMEOUT_MS / 2:.0f} ms)")
if stopped is not None:
    print(f"monitor killed: robot stopped after {stopped * 1e3:.0f} ms (deadline {TIMEOUT_MS} ms)")
for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
