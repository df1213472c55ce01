"""A kinematic unicycle integrated in Python, a ROS 2 robot for the checks:
it publishes nav_msgs/Odometry every tick (1 kHz) and applies the newest
geometry_msgs/TwistStamped (or Twist) command, zeroing it when none has come
for its own timeout (docs/protocol.md, "What the robot must do").

It can also be hostile from inside the session the daemon locked onto:
with --inject, at every --inject-every-th tick it publishes a bad state (of
the kinds below, in turn) in place of the good one, so the daemon's rules
are tested on the publisher it trusts, not only on strangers.

Its status (pose, counts of what it sent and received) goes to --status as
JSON every 50 ms, so a check can read it even after a kill -9.
"""

import argparse
import gc
import math
import os
import signal
import time

import bus
import msgs
from common import read_json, write_json

# The bad states: (name, whether docs/ros2.md says the daemon must refuse it
# for this model). The twist is not used by a model without v and omega.
KINDS = {
    "nan_x": True,        # pose.position.x = NaN
    "big_y": True,        # pose.position.y = 1e308 (magnitude above 1e6)
    "inf_x": True,        # pose.position.x = +inf
    "nan_quat": True,     # orientation.z = NaN
    "zero_quat": True,    # a quaternion of norm 0
    "tiny_quat": True,    # a quaternion of norm 1e-9
    "wrong_frame": True,  # header.frame_id = "map"
    "wrong_child": True,  # child_frame_id = "base_footprint"
    "replay": True,       # the previous good state again (same stamp)
    "zero_stamp": True,   # a stamp of 0 after real ones
    "nan_twist": False,   # twist.linear.x = NaN (unused by kinematic_unicycle)
    "big_twist": False,   # twist.angular.z = 1e308 (unused by kinematic_unicycle)
}


def parse():
    p = argparse.ArgumentParser()
    p.add_argument("--state", default="0,0,0")
    p.add_argument("--from-status", help="start where this status file says")
    p.add_argument("--status", required=True)
    p.add_argument("--tick", type=float, default=0.001)
    p.add_argument("--stamp-mod", type=int, default=3, help="stamps are this mod 10 ns")
    p.add_argument("--standby", action="store_true", help="publish from SIGUSR1 on")
    p.add_argument("--state-topic", default="odom")
    p.add_argument("--command-topic", default="cmd_vel")
    p.add_argument("--command-type", default="twist_stamped")
    p.add_argument("--frame", default="odom")
    p.add_argument("--child", default="base_link")
    p.add_argument("--timeout", type=float, default=0.05)
    p.add_argument("--umax", default="1,2")
    p.add_argument("--mass", type=float, default=0.0,
                   help="> 0: the dynamic unicycle (states x, y, theta, v, omega), "
                        "driven by a geometry_msgs/Wrench (F, tau)")
    p.add_argument("--inertia", type=float, default=0.08)
    p.add_argument("--inject", default="", help="comma-separated kinds of KINDS")
    p.add_argument("--inject-after", type=float, default=2.0)
    p.add_argument("--inject-every", type=int, default=25)
    p.add_argument("--inject-count", type=int, default=10, help="of each kind")
    return p.parse_args()


class Stamps:
    """Growing stamps, each congruent to mod (mod 10): a check tells two
    robots' states (and the commands answering them) apart by the last digit."""

    def __init__(self, mod):
        self.mod, self.last = mod, 0

    def next(self):
        ns = time.time_ns() // 10 * 10 + self.mod
        if ns <= self.last:
            ns = self.last + 10
        self.last = ns
        return ns


def odometry(a, x, y, th, v, w, ns):
    m = msgs.Odometry()
    m.header.stamp = msgs.stamp_from_ns(ns)
    m.header.frame_id = a.frame
    m.child_frame_id = a.child
    m.pose.pose.position = msgs.Point(x=x, y=y, z=0.0)
    m.pose.pose.orientation = msgs.yaw_to_quaternion(th)
    m.twist.twist.linear.x = v
    m.twist.twist.angular.z = w
    return m


def spoil(m, kind, prev):
    """m made bad in the way `kind` names (prev: the last good state sent)."""
    if kind == "nan_x":
        m.pose.pose.position.x = math.nan
    elif kind == "big_y":
        m.pose.pose.position.y = 1e308
    elif kind == "inf_x":
        m.pose.pose.position.x = math.inf
    elif kind == "nan_quat":
        m.pose.pose.orientation.z = math.nan
    elif kind == "zero_quat":
        m.pose.pose.orientation = msgs.Quaternion(x=0.0, y=0.0, z=0.0, w=0.0)
    elif kind == "tiny_quat":
        m.pose.pose.orientation = msgs.Quaternion(x=0.0, y=0.0, z=0.0, w=1e-9)
    elif kind == "wrong_frame":
        m.header.frame_id = "map"
    elif kind == "wrong_child":
        m.child_frame_id = "base_footprint"
    elif kind == "replay":
        return prev
    elif kind == "zero_stamp":
        m.header.stamp = msgs.Time(sec=0, nanosec=0)
    elif kind == "nan_twist":
        m.twist.twist.linear.x = math.nan
    elif kind == "big_twist":
        m.twist.twist.angular.z = 1e308
    else:
        raise SystemExit(f"unknown kind {kind}")
    return m


def command(s, ctype):
    """(v, omega), or (F, tau) for a Wrench."""
    if ctype is msgs.Wrench:
        return (s.force.x, s.torque.z)
    tw = s.twist if ctype is msgs.TwistStamped else s
    return (tw.linear.x, tw.angular.z)


def main():
    a = parse()
    stop = bus.Stop()
    go = [not a.standby]
    signal.signal(signal.SIGUSR1, lambda *_: go.__setitem__(0, True))
    x, y, th = map(float, a.state.split(","))
    vmax, wmax = map(float, a.umax.split(","))
    b = bus.Bus()
    dynamic = a.mass > 0
    ctype = {"twist_stamped": msgs.TwistStamped, "twist": msgs.Twist,
             "wrench": msgs.Wrench}[a.command_type]
    w_state = b.writer(a.state_topic, msgs.Odometry, msgs.SENSOR_DATA)
    r_cmd = b.reader(a.command_topic, ctype, bus.RELIABLE_DEEP)
    kinds = [k for k in a.inject.split(",") if k]
    st = {"x": x, "y": y, "th": th, "sent": 0, "bad": {k: 0 for k in kinds},
          "cmds": 0, "nonfinite_cmds": 0, "out_of_bounds": 0, "last_cmd": [0.0, 0.0],
          "max_gap_ms": 0.0, "started": False, "pid": os.getpid()}
    st["matched"] = bus.wait_matched(w_state, 10.0)
    write_json(a.status, st)
    while not go[0] and not stop:
        time.sleep(0.001)
    if a.from_status:  # a new process for the same robot: carry on from its pose
        s = read_json(a.from_status)
        x, y, th = s["x"], s["y"], s["th"]
    stamps = Stamps(a.stamp_mod)
    r_cmd.take(N=100000)  # what came while standing by answered another robot
    u, u_at = (0.0, 0.0), -1e9
    v = w = 0.0  # the dynamic unicycle's speeds
    t0 = last = time.monotonic()
    nxt, tick_i, last_status, prev = t0, 0, 0.0, None
    st["started"] = True
    gc.disable()  # a full collection stalls the loop for milliseconds; refcounts free the rest
    while not stop:
        now = time.monotonic()
        for s in r_cmd.take(N=1000):
            c = command(s, ctype)
            st["cmds"] += 1
            if not (math.isfinite(c[0]) and math.isfinite(c[1])):
                st["nonfinite_cmds"] += 1
                continue
            if abs(c[0]) > vmax + 1e-9 or abs(c[1]) > wmax + 1e-9:
                st["out_of_bounds"] += 1
                continue
            u, u_at = c, now
            st["last_cmd"] = list(c)
        uu = u if now - u_at <= a.timeout else (0.0, 0.0)
        dt = now - last
        if dynamic:  # F and tau accelerate; the pose moves at the new speeds
            v += uu[0] / a.mass * dt
            w += uu[1] / a.inertia * dt
        else:
            v, w = uu
        st["max_gap_ms"] = max(st["max_gap_ms"], dt * 1e3) if tick_i > 10 else 0.0
        last = now
        # exact integration of the unicycle over dt at constant (v, w)
        if abs(w) > 1e-9:
            x += v / w * (math.sin(th + w * dt) - math.sin(th))
            y -= v / w * (math.cos(th + w * dt) - math.cos(th))
        else:
            x += v * dt * math.cos(th)
            y += v * dt * math.sin(th)
        th += w * dt
        m = odometry(a, x, y, th, v, w, stamps.next())
        kind = None
        if kinds and now - t0 >= a.inject_after and tick_i % a.inject_every == 0:
            todo = [k for k in kinds if st["bad"][k] < a.inject_count]
            if todo and prev is not None:
                kind = todo[(tick_i // a.inject_every) % len(todo)]
        if kind:
            w_state.write(spoil(m, kind, prev))
            st["bad"][kind] += 1
        else:
            w_state.write(m)
            st["sent"] += 1
            prev = m
        tick_i += 1
        if now - last_status >= 0.05:
            st.update(x=x, y=y, th=th, v=v, w=w, t=now)
            write_json(a.status, st)
            last_status = now
        nxt += a.tick
        if nxt < time.monotonic():
            nxt = time.monotonic() + a.tick  # late: skip, never burst
        time.sleep(max(0.0, nxt - time.monotonic()))
    st.update(x=x, y=y, th=th, t=time.monotonic(), done=True)
    write_json(a.status, st)


if __name__ == "__main__":
    main()
