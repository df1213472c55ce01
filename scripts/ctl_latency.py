#!/usr/bin/env python3
"""Command latency, socket to adoption: sends a set point on the control socket at a
random moment every 1-2 s (two points in turn), notes the daemon's time just before
(`t_s` from `stats`), and, after the run, finds in the record the tick from which
the fast loop followed each set point. A client written from docs/protocol.md.

    ctl_latency.py SOCKET SECONDS RECORD.csv   (run while the daemon runs;
    it waits for the record to be complete before reading it)
"""
import csv
import json
import random
import socket
import sys
import time


def main(path, seconds, record):
    deadline = time.monotonic() + 10
    while True:
        try:
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            s.connect(path)
            break
        except OSError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.05)
    replies = s.makefile("r")

    def ask(cmd):
        s.sendall((json.dumps(cmd) + "\n").encode())
        return json.loads(replies.readline())

    rng = random.Random(1)
    start = time.monotonic()
    sent = []  # (daemon time just before, point)
    points = [[1.0, 1.0], [0.5, 1.5]]
    time.sleep(2.0)
    while time.monotonic() - start < seconds - 3:
        point = points[len(sent) % 2]
        before = ask({"cmd": "stats"})["stats"]["t_s"]
        assert ask({"cmd": "setpoint", "point": point})["ok"]
        sent.append((before, point))
        time.sleep(rng.uniform(1.0, 2.0))
    s.close()
    while time.monotonic() - start < seconds + 3:
        time.sleep(0.2)
    rows = csv.DictReader(open(record))
    changes = []
    last = None
    for row in rows:
        r = [float(row["r_x"]), float(row["r_y"])]
        if r != last:
            changes.append((float(row["t"]), r))
            last = r
    lat = []
    for before, point in sent:
        after = [t for t, r in changes if r == point and t > before]
        if after:
            lat.append(after[0] - before)
    lat.sort()
    print(json.dumps({"setpoints": len(sent), "followed": len(lat),
                      "latency_p50_s": round(lat[len(lat) // 2], 3),
                      "latency_min_s": round(lat[0], 3), "latency_max_s": round(lat[-1], 3)}))


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]), sys.argv[3])
