#!/usr/bin/env python3
"""The MuJoCo unicycle robot as a ROS 2 participant (Cyclone DDS).

Written from docs/ros2.md and the ROS 2 message definitions alone: every tick
(control.tick, 1 ms) it steps MuJoCo on absolute deadlines and publishes
nav_msgs/Odometry on the state topic (ros2.state_topic, "odom"): frame "odom",
child "base_link", the pose of the axle's midpoint with the yaw as a
quaternion, twist linear.x = v, angular.z = omega, header.stamp from the
system clock, strictly growing. Between deadlines it takes the newest
geometry_msgs/Wrench from the command topic (ros2.command_topic, "cmd_vel"):
force.x = F, torque.z = tau. Like a real robot it refuses an input outside
control.input_min/input_max and zeroes its actuators when no command has
arrived for its watchdog's timeout (link.timeout, 20 ms).

The physics is scripts/mujoco's (unicycle_sim.py), the one the UDP robot
runs, and --record writes the same trace.

    python mujoco_robot.py --config config/ros2.toml --duration 20 --record robot.csv
"""

import argparse
import sys
import time

import robot_common as rc  # sets the path to scripts/mujoco first
import dds
import msgs
from unicycle_sim import MODEL_XML, Clock, Trace, UnicycleSim, load_config, place, robot_table


def odometry(state, stamp_ns, keys):
    x, y, th, v, omega = state
    msg = msgs.Odometry(child_frame_id=keys["child_frame_id"])
    msg.header.stamp = msgs.stamp_from_ns(stamp_ns)
    msg.header.frame_id = keys["frame_id"]
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation = msgs.yaw_to_quaternion(th)
    msg.twist.twist.linear.x, msg.twist.twist.angular.z = v, omega
    return msg


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", required=True)
    ap.add_argument("--duration", type=float, required=True)
    ap.add_argument("--record", help="CSV: t, state, input applied, input age, stop")
    ap.add_argument("--model", default=MODEL_XML)
    args = ap.parse_args()

    cfg = load_config(args.config)
    robot = robot_table(cfg, "mujoco_robot.py")
    keys = rc.ros2_keys(cfg)
    tick = cfg["control"].get("tick", 0.001)
    lo, hi = rc.bounds(cfg, 2)
    watchdog = rc.Watchdog(2, cfg.get("link", {}).get("timeout", 0.02))

    place(cfg.get("realtime", {}), "mujoco_robot.py")
    sim = UnicycleSim(robot, tick, args.model)
    node = dds.Node(dds.domain_id(cfg), keys["namespace"])
    states = node.writer(keys["state_topic"], msgs.Odometry, rc.state_qos(keys))
    commands = node.reader(keys["command_topic"], msgs.Wrench, rc.command_qos(keys))
    stamps = rc.Stamps()

    def publish():
        states.write(odometry(sim.state(), stamps.next(), keys))

    trace = Trace(args.record)
    rc.realtime_heap()
    clock = Clock(tick, args.duration)
    received = rejected = nonzero_rest = 0
    publishers = set()
    publish()
    while clock.running():
        deadline = clock.deadline()
        while commands.wait(deadline):
            for msg, at in commands.take():
                u = (msg.force.x, msg.torque.z)
                # docs/ros2.md: "the rest 0".
                nonzero_rest += any((msg.force.y, msg.force.z, msg.torque.x, msg.torque.y))
                if not rc.acceptable(u, lo, hi):
                    rejected += 1
                    continue
                received += 1
                publishers.add(msg.sample_info.publication_handle)
                watchdog.update(u, at)
        now = time.monotonic_ns()
        u = watchdog.applied(now)
        sim.apply(u)
        sim.step(clock.advance(now))
        publish()
        trace.row(clock.n * tick, sim.state(), u, watchdog.age_s(now), False)
    trace.close()
    print(
        f"mujoco_robot.py: ticks={clock.n} commands={received} rejected={rejected} "
        f"command_publishers={len(publishers)} timeout_ticks={watchdog.timeout_ticks} "
        f"nonzero_unused_fields={nonzero_rest}",
        file=sys.stderr,
    )


if __name__ == "__main__":
    main()
