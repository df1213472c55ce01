#!/usr/bin/env python3
"""A kinematic unicycle robot for timing the state -> command round trip,
over ROS 2 (Cyclone DDS) or over rhcd's UDP plant link, the same robot on
either: every tick (control.tick, 1 ms, absolute deadlines) it integrates
(x, y, theta) under the newest (v, omega) and sends its state; for every
command answering a state it has not seen answered before, it takes
now - that state's stamp.

- ros2: nav_msgs/Odometry out (header.stamp: the system clock), in
  geometry_msgs/TwistStamped whose header.stamp is the stamp of the state it
  answers (docs/ros2.md); the round trip is measured on the system clock.
- udp: docs/protocol.md, version 3, model kinematic_unicycle (n = 3, m = 2);
  stamp_ns is the monotonic clock, echoed in every input.

Both zero the velocities when no command has arrived for link.timeout (20 ms).
With --tf-static PARENT CHILD X Y YAW (ros2 only) it first publishes that
transform on /tf_static, as a localizer or static_transform_publisher does
(tf2's QoS: reliable, transient local, keep last 1), and keeps it published.
Writes a JSON summary (--json): samples, p50/p99/p99.9 in µs, and counts.

    python bench_robot.py --transport ros2 --config config/ros2_kinematic.toml --duration 12 --json out.json
"""

import argparse
import json
import math
import os
import socket
import struct
import sys
import time

import robot_common as rc  # sets the path to scripts/mujoco first
from unicycle_sim import Clock, load_config, place, quantile_us

STATE = struct.Struct("<4sHHHHIQQQQQQ3d")  # docs/protocol.md, n = 3
INPUT = struct.Struct("<4sHHHHIQQQQQQQ2d")  # m = 2
N, M, VERSION, FLAG_STOP = 3, 2, 3, 1


def fnv1a(text):
    h = 0xCBF29CE484222325
    for b in text.encode():
        h = ((h ^ b) * 0x100000001B3) % 2**64
    return h


MODEL = fnv1a("kinematic_unicycle")


class Ros2Link:
    """Odometry out, TwistStamped in."""

    def __init__(self, cfg, tf_static=None):
        import dds
        import msgs

        self.msgs = msgs
        self.keys = rc.ros2_keys(cfg)
        node = dds.Node(dds.domain_id(cfg), self.keys["namespace"])
        if tf_static:
            parent, child, x, y, yaw = tf_static
            # Kept as a field: the writer (and its transient-local sample)
            # lives as long as the robot.
            self.tf_static = node.writer("/tf_static", msgs.TFMessage, msgs.TF_STATIC)
            t = msgs.transform(parent, child, float(x), float(y), float(yaw), time.time_ns())
            self.tf_static.write(msgs.TFMessage(transforms=[t]))
        self.states = node.writer(self.keys["state_topic"], msgs.Odometry, rc.state_qos(self.keys))
        self.commands = node.reader(self.keys["command_topic"], msgs.TwistStamped, rc.command_qos(self.keys))
        self.stamps = rc.Stamps()
        self.wrong_frame = self.nonzero_rest = 0
        self.rtt_ns = 0  # ROS 2 has no field for it

    def send(self, x, u):
        m = self.msgs.Odometry(child_frame_id=self.keys["child_frame_id"])
        m.header.stamp = self.msgs.stamp_from_ns(self.stamps.next())
        m.header.frame_id = self.keys["frame_id"]
        m.pose.pose.position.x, m.pose.pose.position.y = x[0], x[1]
        m.pose.pose.orientation = self.msgs.yaw_to_quaternion(x[2])
        m.twist.twist.linear.x, m.twist.twist.angular.z = u
        self.states.write(m)

    def receive(self, deadline):
        """[(u, answered stamp, arrival ns on that stamp's clock, stop)]."""
        out = []
        while self.commands.wait(deadline):
            for msg, _ in self.commands.take():
                now = time.time_ns()
                t = msg.twist
                if msg.header.frame_id != self.keys["child_frame_id"]:
                    self.wrong_frame += 1
                if any((t.linear.y, t.linear.z, t.angular.x, t.angular.y)):
                    self.nonzero_rest += 1
                out.append(((t.linear.x, t.angular.z), self.msgs.ns_from_stamp(msg.header.stamp), now, False))
        return out

    def counts(self):
        return {"wrong_frame_id": self.wrong_frame, "nonzero_unused_fields": self.nonzero_rest}


class UdpLink:
    """docs/protocol.md's state and input datagrams, without a key."""

    def __init__(self, cfg):
        host, port = cfg.get("link", {}).get("listen", "127.0.0.1:7600").rsplit(":", 1)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.connect((host, int(port)))
        self.sock.setblocking(False)
        self.session = int.from_bytes(os.urandom(8), "little") | 1
        self.seq, self.daemon, self.newest = 0, None, None
        self.rejected = self.late = 0
        # An input answering a state older than this is refused (held on the way).
        self.timeout = round(cfg.get("link", {}).get("timeout", 0.02) * 1e9)
        self.rtt_ns = 0  # the latest round trip, reported in every state

    def send(self, x, u):
        self.seq += 1
        body = STATE.pack(b"RHCS", VERSION, 0, N, M, 0, MODEL, self.session, self.daemon or 0,
                          self.seq, time.monotonic_ns(), self.rtt_ns, *x)
        try:
            self.sock.send(body)
        except OSError:
            pass

    def receive(self, deadline):
        import select

        out = []
        while True:
            left = deadline - time.monotonic_ns()
            if left <= 0 or not select.select([self.sock], [], [], left / 1e9)[0]:
                return out
            while True:
                try:
                    data = self.sock.recv(256)
                except (BlockingIOError, ConnectionRefusedError):
                    break
                now = time.monotonic_ns()
                if len(data) != INPUT.size:
                    self.rejected += 1
                    continue
                f = INPUT.unpack(data)
                if f[0] != b"RHCU" or f[1] != VERSION or (f[3], f[4], f[6]) != (N, M, MODEL) or f[8] != self.session:
                    self.rejected += 1
                    continue
                if now - f[11] > min(f[12], self.timeout):
                    self.late += 1  # it answers a state older than its timeout
                    continue
                if self.daemon is None:  # the daemon run this session follows, echoed
                    self.daemon = f[7]
                if f[7] != self.daemon:  # another run's input
                    self.rejected += 1
                    continue
                if self.newest is not None and f[9] <= self.newest:
                    continue
                self.newest = f[9]
                out.append(((f[13], f[14]), f[11], now, bool(f[2] & FLAG_STOP)))

    def counts(self):
        return {"rejected_datagrams": self.rejected, "late_inputs": self.late}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--transport", choices=["ros2", "udp"], required=True)
    ap.add_argument("--config", required=True)
    ap.add_argument("--duration", type=float, required=True)
    ap.add_argument("--json", help="the summary, as JSON")
    ap.add_argument("--record", help="CSV: t, x, y, theta, v, omega applied, input age")
    ap.add_argument("--tf-static", nargs=5, metavar=("PARENT", "CHILD", "X", "Y", "YAW"),
                    help="ros2: publish this transform on /tf_static first")
    args = ap.parse_args()
    cfg = load_config(args.config)
    if cfg.get("model", {}).get("kind") != "kinematic_unicycle":
        sys.exit("bench_robot.py: needs model.kind = kinematic_unicycle")
    plant = cfg["plant"]
    x = list(map(float, plant.get("robot", plant).get("initial_state", [0.0, 0.0, 0.0])))
    tick = cfg["control"].get("tick", 0.001)
    lo, hi = rc.bounds(cfg, M)
    watchdog = rc.Watchdog(M, cfg.get("link", {}).get("timeout", 0.02))

    place(cfg.get("realtime", {}), "bench_robot.py")
    link = Ros2Link(cfg, args.tf_static) if args.transport == "ros2" else UdpLink(cfg)
    rc.realtime_heap()
    clock = Clock(tick, args.duration)
    answered, rtts = set(), []
    commands = refused = 0
    u = (0.0, 0.0)
    record = open(args.record, "w") if args.record else None
    if record:
        record.write("t,x,y,theta,v,omega,input_age\n")
    link.send(x, u)
    while clock.running():
        for cmd, stamp, now, stop in link.receive(clock.deadline()):
            if stamp not in answered and stamp > 0:
                answered.add(stamp)
                rtts.append(now - stamp)
                link.rtt_ns = max(now - stamp, 1)
            if not rc.acceptable(cmd, lo, hi):
                refused += 1
                continue
            commands += 1
            watchdog.update((0.0, 0.0) if stop else cmd, time.monotonic_ns())
        now = time.monotonic_ns()
        u = watchdog.applied(now)
        for _ in range(clock.advance(now)):
            th = x[2]
            x = [x[0] + tick * u[0] * math.cos(th), x[1] + tick * u[0] * math.sin(th), th + tick * u[1]]
        link.send(x, u)
        if record:
            age = watchdog.age_s(now)
            record.write(",".join(map(str, (clock.n * tick, *x, *u, "" if age is None else age))) + "\n")
    if record:
        record.close()
    rtts.sort()
    summary = {
        "transport": args.transport,
        "ticks": clock.n,
        "commands": commands,
        "refused": refused,
        "timeout_ticks": watchdog.timeout_ticks,
        "samples": len(rtts),
        "rtt_p50_us": quantile_us(rtts, 0.5),
        "rtt_p99_us": quantile_us(rtts, 0.99),
        "rtt_p999_us": quantile_us(rtts, 0.999),
        "final_state": x,
        **link.counts(),
    }
    print("bench_robot.py: " + " ".join(f"{k}={v}" for k, v in summary.items()), file=sys.stderr)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(summary, f)


if __name__ == "__main__":
    main()
