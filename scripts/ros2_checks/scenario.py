"""The kinematic-unicycle set-up most checks start from: rhcd on a config
derived from config/ros2_kinematic.toml, the Python unicycle as its robot and
an observer on the command topic.

Derived settings, and why:
- `safety.max_sample_age` = 0.1 s (the shipped 0.01 s is ten ticks): the
  robot is a Python loop on a 2-core machine shared with other builds, whose
  wake-ups were seen late by up to 53 ms; at a shorter age it trips the safe
  state by itself and blurs what a check counts. The kill check measures the
  daemon against whatever value is set here.
- `report.summary_interval` = 1 s, so /diagnostics carries a status a second.
- one fixed set point where the robot starts, so "steady state" is at rest.
"""

import math
import os
import time

import msgs
from common import (
    Daemon, merge, note, read_json, require, unicycle_point, wait_for, write_config,
)

MAX_SAMPLE_AGE = 0.1
LA = 0.25  # kinematic_unicycle's default la (`rhcd models`)


def ros2_keys(cfg):
    """The [ros2] names in force, with docs/ros2.md's defaults."""
    r = cfg.get("ros2", {})
    return {
        "namespace": r.get("namespace", "/"),
        "state_topic": r.get("state_topic", "odom"),
        "command_topic": r.get("command_topic", "cmd_vel"),
        "goal_topic": r.get("goal_topic", "goal_pose"),
        "diagnostics_topic": r.get("diagnostics_topic", "/diagnostics"),
        "frame_id": r.get("frame_id", "odom"),
        "child_frame_id": r.get("child_frame_id", "base_link"),
    }


def kinematic_config(ctx, start=(0.0, 0.0, 0.0), over=None, name="rhcd.toml"):
    point = unicycle_point(start, LA)
    base = {
        "safety": {"max_sample_age": MAX_SAMPLE_AGE},
        "report": {"summary_interval": 1.0},
        "reference": {"waypoints": [list(point)], "dwell": 1000.0},
    }
    cfg_over = base if over is None else merge(base, over)
    return write_config(ctx, "ros2_kinematic.toml", cfg_over, name=name, drop=("reference",))


def start_robot(ctx, keys, status, *extra, name="robot"):
    return ctx.spawn(
        "unicycle_robot.py", "--status", status,
        "--state-topic", keys["state_topic"], "--command-topic", keys["command_topic"],
        "--frame", keys["frame_id"], "--child", keys["child_frame_id"], *extra, name=name,
    )


def start_observer(ctx, keys, out, kind="twist_stamped", name="observer"):
    p = ctx.spawn("observer.py", "--topic", keys["command_topic"], "--type", kind,
                  "--out", out, name=name)
    wait_for("the observer's start", lambda: os.path.exists(out + ".ready"), 15)
    return p


def stop_observer(ctx, p, out):
    p.terminate()
    wait_for("the observer's file", lambda: os.path.exists(out + ".done"), 10)


def start(ctx, start=(0.0, 0.0, 0.0), over=None, observe=True, record=False, robot_args=()):
    """Daemon, observer, robot; returns once the daemon controls from the
    robot's states (a second of them counted)."""
    path, cfg = kinematic_config(ctx, start, over)
    keys = ros2_keys(cfg)
    d = Daemon(ctx, path, cfg, record=record)
    obs = ctx.path("commands.jsonl")
    o = start_observer(ctx, keys, obs) if observe else None
    status = ctx.path("robot.json")
    r = start_robot(ctx, keys, status, "--state", ",".join(map(str, start)), *robot_args)
    d.wait_ready()
    wait_for("1000 robot states counted in ros2_messages_in",
             lambda: d.stats().get("ros2_messages_in", 0) >= 1000, 30, poll=0.2)
    return {"daemon": d, "cfg": cfg, "keys": keys, "observer": o, "observer_out": obs,
            "robot": r, "status": status}


def robot_point(status_path):
    s = read_json(status_path)
    require(s is not None, f"no robot status in {status_path}")
    return unicycle_point((s["x"], s["y"], s["th"]), LA), s


def reach(ctx, status_path, goal, tol=0.05, timeout=15.0, daemon=None):
    """Until the robot's regulated point is within tol of goal; the seconds taken."""
    t0 = time.monotonic()

    def there():
        if daemon is not None:
            daemon.alive()
        (px, py), _ = robot_point(status_path)
        return math.hypot(px - goal[0], py - goal[1]) <= tol

    wait_for(f"the robot's point within {tol} m of {goal}", there, timeout, poll=0.1)
    dt = time.monotonic() - t0
    note(ctx, f"reached {goal} within {tol} m in {dt:.2f} s")
    return dt


def goal_msg(keys, x, y, frame=None):
    m = msgs.PoseStamped()
    m.header.frame_id = keys["frame_id"] if frame is None else frame
    m.header.stamp = msgs.stamp_from_ns(time.time_ns())
    m.pose.position = msgs.Point(x=x, y=y, z=0.0)
    return m
