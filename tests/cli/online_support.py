"""What the online tests share (test_online.py, test_online_stall.py): the
monitor's per-stream counts, the accounting of every frame perceive made, and
the processes `ssm run` started."""
import json
import os
import re

TIMING = {"STALE", "LOST", "TIMEOUT"}  # channel faults a stalled process causes


def monitor_counts(monitor_err):
    """The monitor's last counts line on standard error: (human, robot) dicts, or None."""
    m = re.search(r"human (\{.*?\}); robot (\{.*?\})", monitor_err)
    return (json.loads(m.group(1)), json.loads(m.group(2))) if m else None


def account(what, perceived, monitor_err, max_refused):
    """Each frame perceive made (perceived: its counts line) against the monitor's
    counts per stream; at most max_refused of the frames refused for timing.
    (problems, frames accepted, summary, (human, robot) counts)."""
    counts = monitor_counts(monitor_err)
    if not counts:
        return [f"{what}: the monitor printed no counts: {monitor_err[-300:]}"], -1, "", None
    hum, rob = counts
    sent, not_sent = perceived["frames"], perceived["not_sent"]
    problems = []
    for name, c in (("human", hum), ("robot", rob)):
        other = {k: v for k, v in c.items() if k not in TIMING | {"accepted"} and v}
        if other:
            problems.append(f"{what}: the {name} stream had faults other than timing: {other}")
    # A frame the socket refused never arrives; the next one that does is LOST (refused too).
    refused = sent - hum["accepted"]
    if hum["STALE"] + hum["LOST"] + not_sent != refused or hum["LOST"] > not_sent:
        problems.append(f"{what}: {sent} frames made, {hum['accepted']} accepted, {hum['STALE']} STALE, "
                        f"{hum['LOST']} LOST, {not_sent} refused by the socket: frames unaccounted for")
    if refused > max_refused * sent:
        problems.append(f"{what}: {refused} of {sent} frames refused for timing (> {max_refused:.0%})")
    summary = (f"{hum['accepted']} of {sent} frames accepted ({hum['STALE']} STALE, {not_sent} refused by "
               f"the socket, {hum['LOST']} LOST; robot stream {rob['accepted']} accepted, STALE {rob['STALE']}, "
               f"LOST {rob['LOST']}, TIMEOUT {rob['TIMEOUT']})")
    return problems, hum["accepted"], summary, counts


def children_of(pid):
    """{command: pid} of the processes whose parent is pid (`ssm run`'s monitor, robot, perceive)."""
    kids = {}
    for d in os.listdir("/proc"):
        try:
            stat = open(f"/proc/{d}/stat").read()
            cmd = open(f"/proc/{d}/cmdline").read().split("\0")
        except OSError:
            continue
        if d.isdigit() and int(stat.rsplit(")", 1)[1].split()[1]) == pid:
            kids[cmd[1] if len(cmd) > 1 else d] = int(d)
    return kids
