#!/usr/bin/env python3
"""The table of scripts/ros2_bench.sh: the state -> command round trip over
ROS 2 beside the UDP link's, as the robot measures it (now - the stamp of the
state a command answers) and as the daemon reports it, the fast loop's tick
execution, and the closed-loop cost of the same robot on the same schedule
over either link.

    python bench_table.py DIR     (DIR: ros2.json ros2.log udp.json udp.log [plant.log])
"""

import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from rhcd_log import final_summary  # noqa: E402


def fmt(v, digits=1):
    return "" if v is None else f"{v:.{digits}f}"


def main():
    d = sys.argv[1]
    rows = []
    for name, link, robot_name in (
        ("ros2", "ROS 2 (Cyclone DDS robot, RustDDS daemon)", "Python, bench_robot.py"),
        ("udp", "UDP plant link (docs/protocol.md)", "Python, bench_robot.py"),
        ("plant", "UDP plant link (docs/protocol.md)", "Rust, `rhcd plant`"),
    ):
        log = os.path.join(d, f"{name}.log")
        if not os.path.exists(log):
            continue
        s = final_summary(log)
        robot_path = os.path.join(d, f"{name}.json")
        r = json.load(open(robot_path)) if os.path.exists(robot_path) else {}
        if name == "ros2":
            daemon_rtt = (s.get("ros2_round_trip_p50_us"), s.get("ros2_round_trip_p99_us"))
            what = "arrival → publication"
        else:
            daemon_rtt = (s.get("link_rtt_p50_us"), s.get("link_rtt_p99_us"))
            what = "robot's, reported"
        rows.append((link, robot_name, r.get("samples"), r.get("rtt_p50_us"), r.get("rtt_p99_us"),
                     r.get("rtt_p999_us"), f"{fmt(daemon_rtt[0])} / {fmt(daemon_rtt[1])} ({what})",
                     s.get("loop_exec_p99_us"), s.get("deadline_misses"), s.get("safety_trips"),
                     s.get("link_losses"), s.get("cost")))
    print("| link | robot | round trips | robot: p50 µs | p99 µs | p99.9 µs | daemon: round trip p50 / p99 µs "
          "| tick exec p99 µs | deadline misses | safety trips | link losses | cost |")
    print("|---|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|")
    for r in rows:
        cells = [r[0], r[1], "" if r[2] is None else str(r[2]), fmt(r[3]), fmt(r[4]), fmt(r[5]), r[6],
                 fmt(r[7], 2), str(r[8]), str(r[9]), str(r[10]), fmt(r[11], 4)]
        print("| " + " | ".join(cells) + " |")
    costs = {name: final_summary(os.path.join(d, f"{name}.log"))["cost"] for name in ("ros2", "udp")
             if os.path.exists(os.path.join(d, f"{name}.log"))}
    if len(costs) == 2:
        print(f"closed-loop cost, same Python robot and schedule: over ROS 2 {costs['ros2']:.4f}, "
              f"over UDP {costs['udp']:.4f}, ROS 2 / UDP = {costs['ros2'] / costs['udp']:.4f}")


if __name__ == "__main__":
    main()
