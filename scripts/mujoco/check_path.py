#!/usr/bin/env python3
"""Checks a daemon run against a robot: the output point must come within
--radius of each waypoint before the set point moves on, with no safety trip.
Prints one row per dwell window, writes the path against the waypoints as an
SVG, and exits 1 on a failure.

    python check_path.py --config config/external.toml --trace daemon.csv \
        --log daemon.log --figure path.svg [--radius 0.25]
"""

import argparse
import csv
import math
import os
import sys
import tomllib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from rhcd_log import final_summary  # noqa: E402


def robot_la(cfg):
    """L_a of the robot: [plant.robot]'s for a robot in another process
    (over the UDP link or ROS 2), [plant]'s otherwise."""
    plant = cfg["plant"]
    return plant.get("robot", plant)["la"]


def svg(path, points, waypoints, radius):
    xs = [p[0] for p in points] + [w[0] for w in waypoints]
    ys = [p[1] for p in points] + [w[1] for w in waypoints]
    lo_x, hi_x, lo_y, hi_y = min(xs) - 0.4, max(xs) + 0.4, min(ys) - 0.4, max(ys) + 0.4
    scale = 400 / max(hi_x - lo_x, hi_y - lo_y)
    px = lambda x: 20 + (x - lo_x) * scale
    py = lambda y: 20 + (hi_y - y) * scale
    w, h = px(hi_x) + 20, py(lo_y) + 20
    step = max(1, len(points) // 2000)
    line = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in points[::step])
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0f}" height="{h:.0f}">',
        '<rect width="100%" height="100%" fill="white"/>',
    ]
    for i, (x, y) in enumerate(waypoints):
        out.append(
            f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="{radius * scale:.1f}" '
            'fill="none" stroke="gray" stroke-dasharray="4 3"/>'
        )
        out.append(f'<text x="{px(x) + 6:.1f}" y="{py(y) - 6:.1f}" font-size="12">waypoint {i}</text>')
    out.append(f'<polyline points="{line}" fill="none" stroke="blue" stroke-width="1.5"/>')
    out.append(
        f'<text x="20" y="{h - 6:.0f}" font-size="12">output point of the MuJoCo robot (blue); '
        f"circles: {radius} m around each waypoint</text>"
    )
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--config", required=True)
    ap.add_argument("--trace", required=True)
    ap.add_argument("--log", required=True)
    ap.add_argument("--figure", required=True)
    ap.add_argument("--radius", type=float, default=0.25)
    args = ap.parse_args()
    with open(args.config, "rb") as f:
        cfg = tomllib.load(f)
    la = robot_la(cfg)
    waypoints = cfg["reference"]["waypoints"]
    dwell = cfg["reference"]["dwell"]
    tick = cfg["control"].get("tick", 0.001)

    times, points = [], []
    with open(args.trace) as f:
        for row in csv.DictReader(f):
            th = float(row["theta"])
            times.append(float(row["t"]))
            points.append((float(row["x"]) + la * math.cos(th), float(row["y"]) + la * math.sin(th)))
    if not times:
        sys.exit("check_path.py: the trace is empty")

    ok = True
    print("| window (s) | waypoint | closest (m) |")
    print("|---|---|---|")
    k = 0
    while (k + 1) * dwell <= times[-1] + tick:
        wx, wy = waypoints[k % len(waypoints)]
        closest = min(
            math.hypot(x - wx, y - wy)
            for t, (x, y) in zip(times, points)
            if k * dwell <= t < (k + 1) * dwell
        )
        ok &= closest <= args.radius
        print(f"| {k * dwell:g}-{(k + 1) * dwell:g} | ({wx:g}, {wy:g}) | {closest:.3f} |")
        k += 1
    if k == 0:
        ok = False
        print("no whole dwell window in the trace")
    s = final_summary(args.log)
    # The link's figures: ROS 2's when the states came over ROS 2, else the
    # UDP link's round trip.
    shown = ["safety_trips", "deadline_misses", "intervals_due", "link_losses"]
    if s.get("ros2_messages_in", 0) > 0:
        shown += [k for k in s if k.startswith("ros2_")]
    else:
        shown += ["link_rtt_p50_us", "link_rtt_p99_us"]
    print(" ".join(f"{k}={s[k]}" for k in shown + ["loop_exec_p99_us"]) + f" cost={s['cost']:.4f}")
    ok &= s["safety_trips"] == 0
    svg(args.figure, points, waypoints, args.radius)
    print(f"wrote {args.figure}")
    if not ok:
        sys.exit(f"check_path.py: FAILED (radius {args.radius} m, 0 safety trips required)")


if __name__ == "__main__":
    main()
