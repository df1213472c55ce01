"""A bystander on the command topic: it records every command the daemon
publishes (arrival on this host's monotonic and wall clocks, the DDS source
timestamp, the values and, for TwistStamped, the stamp it answers) and writes
them as JSON lines to --out when told to stop (SIGTERM) or every second.

A separate process from the robot, so that what it sees is what any ROS 2
subscriber would see, whatever the robot does or whether it lives.
"""

import argparse
import json
import math
import time

import bus
import msgs

TYPES = {
    "twist_stamped": msgs.TwistStamped,
    "twist": msgs.Twist,
    "float64_multi_array": msgs.Float64MultiArray,
    "wrench": msgs.Wrench,
}


def values(s, kind):
    """(the inputs, the stamp answered, the frame, whether the unused fields are 0)."""
    if kind in ("twist_stamped", "twist"):
        t = s.twist if kind == "twist_stamped" else s
        rest = [t.linear.y, t.linear.z, t.angular.x, t.angular.y]
        stamp, frame = (msgs.ns_from_stamp(s.header.stamp), s.header.frame_id) \
            if kind == "twist_stamped" else (None, None)
        return [t.linear.x, t.angular.z], stamp, frame, rest == [0.0] * 4
    if kind == "wrench":
        rest = [s.force.y, s.force.z, s.torque.x, s.torque.y]
        return [s.force.x, s.torque.z], None, None, rest == [0.0] * 4
    empty = not s.layout.dim and s.layout.data_offset == 0
    return list(s.data), None, None, empty


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--topic", default="cmd_vel")
    p.add_argument("--type", default="twist_stamped", choices=sorted(TYPES))
    p.add_argument("--out", required=True)
    a = p.parse_args()
    stop = bus.Stop()
    b = bus.Bus()
    r = b.reader(a.topic, TYPES[a.type], bus.RELIABLE_DEEP)
    rows, flushed, last_flush = [], 0, time.monotonic()
    with open(a.out + ".ready", "w"):
        pass
    while not stop:
        got = r.take(N=1000)
        if got:
            mono, wall = time.monotonic(), time.time_ns()
            for s in got:
                if not s.sample_info.valid_data:
                    continue
                u, stamp, frame, rest_zero = values(s, a.type)
                rows.append({
                    "mono": mono, "wall": wall, "src": s.sample_info.source_timestamp,
                    "pub": s.sample_info.publication_handle, "u": u, "stamp": stamp,
                    "frame": frame, "rest_zero": rest_zero,
                    "finite": all(math.isfinite(x) for x in u),
                })
        else:
            time.sleep(0.0003)
        if time.monotonic() - last_flush > 1.0:
            with open(a.out, "a") as f:
                for row in rows[flushed:]:
                    f.write(json.dumps(row) + "\n")
            flushed, last_flush = len(rows), time.monotonic()
    with open(a.out, "a") as f:
        for row in rows[flushed:]:
            f.write(json.dumps(row) + "\n")
    with open(a.out + ".done", "w"):
        pass


def load(path):
    """The rows an observer wrote (for the checks), each with "t": when the
    daemon published it, ns of CLOCK_REALTIME: the DDS source timestamp, or the
    arrival here where the writer sent none (or an implausible one)."""
    rows = []
    with open(path) as f:
        for line in f:
            try:
                r = json.loads(line)
            except ValueError:
                continue  # a line cut short by a kill
            r["t"] = r["src"] if 0 <= r["wall"] - r["src"] < 1_000_000_000 else r["wall"]
            rows.append(r)
    return rows


if __name__ == "__main__":
    main()
