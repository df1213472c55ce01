"""Goals in `map` through /tf_static, under a flood of /tf (docs/ros2.md,
"Goals in other frames").

- A localizer's map -> odom (odom at (1, 0.5) in map, turned by 0.3 rad) on
  /tf_static, transient local, published before the goals.
- Then anyone on the domain floods /tf: 100 000 transforms between new frame
  names of some 200 bytes (2 000 messages of 50), with NaN ones and ones whose
  parent is their child among them. The daemon keeps at most 256 pairs: its
  resident memory may not grow by more than MAX_GROWTH_MB over the flood,
  the robot's states are all taken and it does not trip.
- A goal (1.5, 0.2) in map, after the flood, becomes the set point
  R(-0.3)((1.5, 0.2) - (1, 0.5)) = (0.389012, -0.434361) in odom (by hand),
  and the robot reaches it; a goal in a frame no transform links is refused,
  counted once in ros2_rejected, and logged naming both frames.
"""

import math
import time

import bus
import msgs
import scenario
from common import main, note, require, wait_for
from cyclonedds.core import Policy, Qos
from cyclonedds.util import duration

# The flood's 100 000 frame names of some 210 bytes: 21 MB kept if every pair were.
MAX_GROWTH_MB = 8.0
C, S = math.cos(0.3), math.sin(0.3)
WANT = (0.5 * C - 0.3 * S, -0.5 * S - 0.3 * C)  # (1.5, 0.2) in map, in odom

# /tf as tf2's TransformBroadcaster publishes it.
TF = Qos(
    Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
    Policy.History.KeepLast(100),
    Policy.Durability.Volatile,
    bus.XCDR1,
)


def rss_mb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return 0.0


def flood(w):
    pad = "x" * 200
    sent = 0
    for i in range(2000):
        ts = []
        for j in range(50):
            n = i * 50 + j
            t = msgs.transform("odom", f"flood_{n}_{pad}", 0.1, 0.0, 0.0)
            if n % 97 == 0:
                t.transform.translation.x = math.nan
            if n % 89 == 0:
                t.child_frame_id = "odom"
            ts.append(t)
        w.write(msgs.TFMessage(transforms=ts))
        sent += len(ts)
        if i % 20 == 19:
            time.sleep(0.01)
    return sent


def body(ctx):
    s = scenario.start(ctx)
    d, keys = s["daemon"], s["keys"]
    b = bus.Bus(namespace=keys["namespace"])
    static = b.writer("/tf_static", msgs.TFMessage, msgs.TF_STATIC)
    static.write(msgs.TFMessage(transforms=[msgs.transform("map", "odom", 1.0, 0.5, 0.3)]))
    tf = b.writer("/tf", msgs.TFMessage, TF)
    goals = b.writer(keys["goal_topic"], msgs.PoseStamped, msgs.RELIABLE_LAST)
    require(bus.wait_matched(static, 10), "the daemon's /tf_static reader did not match")
    require(bus.wait_matched(tf, 10), "the daemon's /tf reader did not match")
    require(bus.wait_matched(goals, 10), "the daemon's goal reader did not match")
    time.sleep(0.5)
    before = d.stats()
    rss0 = rss_mb(d.proc.pid)
    t0 = time.monotonic()
    sent = flood(tf)
    took = time.monotonic() - t0
    time.sleep(1.0)
    rss1 = rss_mb(d.proc.pid)
    after = d.stats()
    note(ctx, f"{sent} transforms in {took:.1f} s on /tf; rhcd resident {rss0:.1f} -> {rss1:.1f} MB")
    require(rss1 - rss0 <= MAX_GROWTH_MB,
            f"rhcd grew by {rss1 - rss0:.1f} MB over a flood of new frames, over {MAX_GROWTH_MB} MB")
    require(after["safety_trips"] == before["safety_trips"],
            f"a safety trip during the flood: {after['safety_trips']}")
    require(after["ros2_rejected"] == before["ros2_rejected"],
            "the flood's transforms were counted as refused states or goals")
    log = open(d.log_path).read()
    require("256 pairs of frames are kept already" in log, "the full buffer was not logged")

    # A goal in a frame nothing links: refused, naming both frames, once.
    r0 = d.stats()["ros2_rejected"]
    goals.write(scenario.goal_msg(keys, 0.5, 0.5, frame="moon"))
    wait_for("the goal in moon refused", lambda: d.stats()["ros2_rejected"] == r0 + 1, 5)
    line = 'no transform from its frame \\"moon\\" to \\"odom\\"'
    wait_for("the refusal logged", lambda: line in open(d.log_path).read(), 5)

    goals.write(scenario.goal_msg(keys, 1.5, 0.2, frame="map"))
    wait_for("the goal in map as the set point in odom",
             lambda: max(abs(a - b) for a, b in
                         zip((d.stats()["r_x"], d.stats()["r_y"]), WANT)) <= 1e-9, 5)
    scenario.reach(ctx, s["status"], WANT, daemon=d)
    final = d.stats()
    require(final["safety_trips"] == 0, f"{final['safety_trips']} safety trips")
    rc = d.stop()
    require(rc == 0, f"rhcd exited {rc} at ctl stop")
    return (f"{sent} flooding transforms cost {rss1 - rss0:.1f} MB; the goal (1.5, 0.2) in map "
            f"became ({WANT[0]:.6f}, {WANT[1]:.6f}) in odom and was reached")


if __name__ == "__main__":
    main("tf_flood", body)
