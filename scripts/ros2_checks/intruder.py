"""A second publisher on the state topic: valid-looking Odometry (right frames,
growing stamps, finite numbers) of another pose, at --rate per second or, with
--rate 0, as fast as this process can write them. It waits until the
daemon's reader has matched it, then writes for --duration seconds and puts
what it reached in --out: {"sent": n, "seconds": s, "rate": n / s}.
"""

import argparse
import json
import os
import struct
import time

import bus
import msgs
from cyclonedds._clayer import ddspy_write


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--topic", default="odom")
    p.add_argument("--rate", type=float, default=500.0)
    p.add_argument("--duration", type=float, default=3.0)
    p.add_argument("--pose", default="3,-3,1.0", help="x,y,theta it claims")
    p.add_argument("--start-file", help="begin when this file exists")
    p.add_argument("--stamp-mod", type=int, default=5, help="stamps are this mod 10 ns")
    p.add_argument("--out", required=True)
    a = p.parse_args()
    stop = bus.Stop()
    b = bus.Bus()
    w = b.writer(a.topic, msgs.Odometry, msgs.SENSOR_DATA)
    matched = bus.wait_matched(w, 10.0)
    while a.start_file and not os.path.exists(a.start_file) and not stop:
        time.sleep(0.01)
    x, y, th = map(float, a.pose.split(","))
    m = msgs.Odometry()
    m.header.frame_id, m.child_frame_id = "odom", "base_link"
    m.pose.pose.position = msgs.Point(x=x, y=y, z=0.0)
    m.pose.pose.orientation = msgs.yaw_to_quaternion(th)
    # Serialising a sample in Python caps a writer near 15 000 a second: the
    # sample is serialised once and only its stamp (header.stamp, the first
    # field after the 4-byte encapsulation) patched before each raw write.
    raw = bytearray(m.serialize(use_version_2=w._use_version_2))
    raw = raw.ljust((len(raw) + 3) & ~3, b"\0")
    n, t0, last_ns = 0, time.monotonic(), 0
    while not stop:
        now = time.monotonic()
        if now - t0 >= a.duration:
            break
        due = min(int((now - t0) * a.rate) + 1, n + 1000) if a.rate > 0 else n + 1000
        while n < due:
            ns = time.time_ns() // 10 * 10 + a.stamp_mod
            last_ns = ns if ns > last_ns else last_ns + 10
            struct.pack_into("<iI", raw, 4, last_ns // 1_000_000_000, last_ns % 1_000_000_000)
            ddspy_write(w._ref, bytes(raw))
            n += 1
        if a.rate > 0:
            time.sleep(0.0002)
    secs = time.monotonic() - t0
    with open(a.out, "w") as f:
        json.dump({"sent": n, "seconds": secs, "rate": n / secs if secs else 0.0,
                   "matched": matched, "t_start": t0, "t_end": t0 + secs}, f)


if __name__ == "__main__":
    main()
