"""What the ROS 2 robots here share: the [ros2] keys of the config they read
(with docs/ros2.md's defaults), the QoS a key asks for, the robot's stamps,
the input bounds check, and the command watchdog.
"""

import gc
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "mujoco"))

from cyclonedds.core import Policy, Qos  # noqa: E402
from unicycle_sim import load_config  # noqa: E402,F401  (re-exported for the scripts here)

import msgs  # noqa: E402

DEFAULTS = {
    "namespace": "/",
    "state_topic": "odom",
    "command_topic": "cmd_vel",
    "frame_id": "odom",
    "child_frame_id": "base_link",
}


def ros2_keys(cfg):
    """The config's [ros2] table over docs/ros2.md's defaults."""
    keys = dict(DEFAULTS)
    keys.update(cfg.get("ros2", {}))
    return keys


def qos(base, reliability=None, depth=None):
    """base with ros2.*_reliability / ros2.*_depth applied, as the daemon
    applies them to its own side."""
    policies = []
    if reliability == "reliable":
        policies.append(Policy.Reliability.Reliable(max_blocking_time=100_000_000))
    elif reliability == "best_effort":
        policies.append(Policy.Reliability.BestEffort)
    if depth is not None:
        policies.append(Policy.History.KeepLast(int(depth)))
    return Qos(*policies, base=base) if policies else base


def state_qos(keys):
    return qos(msgs.SENSOR_DATA, keys.get("state_reliability"), keys.get("state_depth"))


def command_qos(keys):
    return qos(msgs.RELIABLE_LAST, keys.get("command_reliability"), keys.get("command_depth"))


class Stamps:
    """header.stamp of the robot's states: the system clock (ROS time, as
    any ROS 2 driver stamps), made strictly growing so a clock step back or
    two states in one nanosecond never repeat a stamp (docs/ros2.md refuses
    a stamp that is not above the newest)."""

    def __init__(self):
        self.last = 0

    def next(self):
        self.last = max(time.time_ns(), self.last + 1)
        return self.last


def bounds(cfg, m):
    lo = cfg["control"].get("input_min", [-math.inf] * m)
    hi = cfg["control"].get("input_max", [math.inf] * m)
    return lo, hi


def acceptable(u, lo, hi):
    """A robot refuses a non-finite input or one outside its bounds."""
    return all(math.isfinite(v) and l <= v <= h for l, v, h in zip(lo, u, hi))


class Watchdog:
    """The newest command and when it arrived; zero once none has come for
    timeout (a real robot's drive watchdog: rhcd publishes every tick)."""

    def __init__(self, m, timeout_s):
        self.zero = (0.0,) * m
        self.timeout = round(timeout_s * 1e9)
        self.u, self.at = None, None
        self.timeout_ticks = 0

    def update(self, u, at):
        self.u, self.at = tuple(u), at

    def applied(self, now):
        if self.at is None or now - self.at > self.timeout:
            self.timeout_ticks += 1
            return self.zero
        return self.u

    def age_s(self, now):
        return None if self.at is None else (now - self.at) / 1e9


def realtime_heap():
    """Before a robot's loop: everything made so far moved out of the cyclic
    garbage collector's sight and the collector off. A full collection over
    the objects of cyclonedds and MuJoCo stalls the loop for about 9 ms,
    long enough for the daemon to trip to its safe state; the loop itself
    makes no reference cycles, so reference counting frees all it makes."""
    gc.collect()
    gc.freeze()
    gc.disable()
