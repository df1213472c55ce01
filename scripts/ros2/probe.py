#!/usr/bin/env python3
"""A ROS 2 operator's view of rhcd, on Cyclone DDS: what `ros2 topic echo
/diagnostics` and RViz's "2D Goal Pose" do, without a ROS installation.

    python probe.py [--config C] diagnostics --duration 20 [--json out.json]
        listens to the diagnostics topic (default /diagnostics) and checks what
        docs/ros2.md promises of each status: name "rhcd: controller",
        hardware_id the node name (rhcd), level OK/WARN/ERROR, a one-line
        message, the summary's keys as values. Exits 1 when none came or one
        breaks the page.
    python probe.py [--config C] goal X Y [--delay 1] [--repeat 3]
        publishes a geometry_msgs/PoseStamped goal (reliable, keep last 1).

With --config the domain, namespace, topics and frame are the config's
[ros2] keys (docs/ros2.md's defaults otherwise); --topic, --frame override.
"""

import argparse
import json
import sys
import time

import robot_common as rc
import dds
import msgs
from cyclonedds.core import Policy, Qos

NAME, HARDWARE_ID = "rhcd: controller", "/rhcd"


def diagnostics(args):
    node = dds.Node(args.domain, args.namespace)
    # Deeper than the daemon's keep-last-1 so that no status is lost here.
    inbox = node.reader(args.topic, msgs.DiagnosticArray, Qos(Policy.History.KeepLast(16), base=msgs.RELIABLE_LAST))
    end = time.monotonic_ns() + round(args.duration * 1e9)
    statuses, problems = [], []
    while time.monotonic_ns() < end:
        if not inbox.wait(min(end, time.monotonic_ns() + 100_000_000)):
            continue
        for array, _ in inbox.take():
            for st in array.status:
                values = {kv.key: kv.value for kv in st.values}
                statuses.append({"level": st.level, "name": st.name, "hardware_id": st.hardware_id,
                                 "message": st.message, "values": values,
                                 "stamp_ns": msgs.ns_from_stamp(array.header.stamp)})
                if st.name != NAME:
                    problems.append(f"name {st.name!r}, not {NAME!r}")
                if st.hardware_id != HARDWARE_ID:
                    problems.append(f"hardware_id {st.hardware_id!r}, not {HARDWARE_ID!r}")
                if st.level not in (0, 1, 2):
                    problems.append(f"level {st.level}")
                if "\n" in st.message or not st.message:
                    problems.append(f"message {st.message!r} is not one line")
                if "safety_trips" not in values:
                    problems.append("no safety_trips among the values")
            if len(array.status) != 1:
                problems.append(f"{len(array.status)} statuses in one array, not 1")
    levels = [s["level"] for s in statuses]
    print(f"probe.py diagnostics: {len(statuses)} statuses, levels {levels}", file=sys.stderr)
    if statuses:
        last = statuses[-1]
        print(f"probe.py diagnostics: last: level {last['level']} {last['name']!r} {last['hardware_id']!r} "
              f"{last['message']!r}, {len(last['values'])} values", file=sys.stderr)
    for p in sorted(set(problems)):
        print(f"probe.py diagnostics: against docs/ros2.md: {p}", file=sys.stderr)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"statuses": statuses, "problems": sorted(set(problems))}, f)
    if not statuses or problems:
        sys.exit(1)


def goal(args):
    node = dds.Node(args.domain, args.namespace)
    writer = node.writer(args.topic, msgs.PoseStamped, msgs.RELIABLE_LAST)
    time.sleep(args.delay)
    for i in range(args.repeat):
        msg = msgs.PoseStamped()
        msg.header.stamp = msgs.stamp_from_ns(time.time_ns())
        msg.header.frame_id = args.frame
        msg.pose.position.x, msg.pose.position.y = args.x, args.y
        writer.write(msg)
        if i + 1 < args.repeat:
            time.sleep(0.2)
    time.sleep(0.5)  # a reliable writer stays until the daemon has it
    print(f"probe.py goal: ({args.x}, {args.y}) in {args.frame!r} on {args.topic}", file=sys.stderr)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", help="the daemon's config: its [ros2] keys")
    sub = ap.add_subparsers(dest="what", required=True)
    d = sub.add_parser("diagnostics")
    d.add_argument("--duration", type=float, required=True)
    d.add_argument("--topic")
    d.add_argument("--json")
    g = sub.add_parser("goal")
    g.add_argument("x", type=float)
    g.add_argument("y", type=float)
    g.add_argument("--delay", type=float, default=1.0)
    g.add_argument("--repeat", type=int, default=3)
    g.add_argument("--topic")
    g.add_argument("--frame")
    args = ap.parse_args()
    cfg = rc.load_config(args.config) if args.config else {}
    keys = rc.ros2_keys(cfg)
    args.domain, args.namespace = dds.domain_id(cfg), keys["namespace"]
    if args.topic is None:
        args.topic = keys.get("diagnostics_topic", "/diagnostics") if args.what == "diagnostics" \
            else keys.get("goal_topic", "goal_pose")
    if args.what == "goal" and args.frame is None:
        args.frame = keys["frame_id"]
    diagnostics(args) if args.what == "diagnostics" else goal(args)


if __name__ == "__main__":
    main()
