#!/usr/bin/env python3
"""The soak's operator: a command on the control socket every second and a reload
(SIGHUP, after an edit of a reloadable key) every minute, for SECONDS; writes what
it saw as JSON. A client written from docs/protocol.md ("The control socket").

    soak_commands.py SOCKET CONFIG DAEMON_PID SECONDS OUT.json
"""
import json
import os
import signal
import socket
import sys
import time

# The soak's own four waypoints, and moves among them: the controller keeps working.
SQUARE = [[2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [0.0, 0.0]]
COMMANDS = [
    {"cmd": "stats"},
    {"cmd": "setpoint", "point": [1.0, 1.0]},
    {"cmd": "stats"},
    {"cmd": "pause"},
    {"cmd": "stats"},
    {"cmd": "resume"},
    {"cmd": "stats"},
    {"cmd": "waypoints", "waypoints": SQUARE, "dwell": 4.0},
]


def connect(path, deadline):
    while True:
        try:
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            s.connect(path)
            return s
        except OSError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.05)


def main(path, config, pid, seconds, out):
    start = time.monotonic()
    s = connect(path, start + 10)
    replies = s.makefile("r")
    rtts, errors, sent, reloads = [], [], 0, 0
    text = open(config).read()
    while time.monotonic() - start < seconds:
        cmd = COMMANDS[sent % len(COMMANDS)]
        t0 = time.monotonic()
        s.sendall((json.dumps(cmd) + "\n").encode())
        line = replies.readline()
        rtts.append(time.monotonic() - t0)
        reply = json.loads(line)
        if not reply["ok"]:
            errors.append(reply["error"])
        sent += 1
        if sent % 60 == 0:
            # A reloadable key: the summary interval, 10 s and 9 s in turn.
            old, new = ("summary_interval = 10.0", "summary_interval = 9.0") if reloads % 2 == 0 \
                else ("summary_interval = 9.0", "summary_interval = 10.0")
            text = text.replace(old, new)
            open(config, "w").write(text)
            os.kill(pid, signal.SIGHUP)
            reloads += 1
        time.sleep(max(0.0, start + sent - time.monotonic()))
    rtts.sort()
    q = lambda p: rtts[min(len(rtts) - 1, int(p * len(rtts)))] * 1e6
    json.dump({"commands": sent, "refused": len(errors), "errors": errors[:5], "reloads": reloads,
               "reply_p50_us": q(0.5), "reply_p99_us": q(0.99), "reply_max_us": rtts[-1] * 1e6},
              open(out, "w"))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), sys.argv[5])
