"""A second publisher on the state topic: valid-looking Odometry (right frames,
growing stamps, finite numbers) of another pose, at --rate per second or, with
--rate 0, as fast as this process can write them (a flood). It waits until the
daemon's reader has matched it, then writes for --duration seconds and puts
what it reached in --out: {"sent": n, "seconds": s, "rate": n / s}.
"""

import argparse
import json
import os
import time

import bus
import msgs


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
    period = 1.0 / a.rate if a.rate > 0 else 0.0
    n, t0 = 0, time.monotonic()
    nxt, last_ns = t0, 0
    while not stop:
        now = time.monotonic()
        if now - t0 >= a.duration:
            break
        ns = time.time_ns() // 10 * 10 + a.stamp_mod
        last_ns = ns if ns > last_ns else last_ns + 10
        m.header.stamp = msgs.stamp_from_ns(last_ns)
        w.write(m)
        n += 1
        if period:
            nxt += period
            time.sleep(max(0.0, nxt - time.monotonic()))
    secs = time.monotonic() - t0
    with open(a.out, "w") as f:
        json.dump({"sent": n, "seconds": secs, "rate": n / secs if secs else 0.0,
                   "matched": matched, "t_start": t0, "t_end": t0 + secs}, f)


if __name__ == "__main__":
    main()
