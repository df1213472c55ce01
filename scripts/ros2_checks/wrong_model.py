"""A message type that does not fit the model is refused when the config is read
(docs/ros2.md, "The messages"): `rhcd run` exits 78 before any thread starts,
with one line naming the key. Each misfit is paired with a control that
differs only in that key and does start, so a refusal is the pairing's and
not some other fault of the derived config.
"""

import signal
import subprocess
import time

from common import RHCD, Daemon, main, note, require, write_config

# The [ros2] keys that choose the message types (docs/ros2.md: "the keys").
STATE_KEY, COMMAND_KEY = "state_type", "command_type"

# (label, base config, [ros2] keys, the key the error must name, control's keys)
CASES = [
    ("Twist command for the cart-pole", "ros2_cartpole.toml",
     {COMMAND_KEY: "geometry_msgs/Twist"}, COMMAND_KEY, {COMMAND_KEY: "std_msgs/Float64MultiArray"}),
    ("TwistStamped command for the cart-pole", "ros2_cartpole.toml",
     {COMMAND_KEY: "geometry_msgs/TwistStamped"}, COMMAND_KEY, None),
    ("Wrench command for the cart-pole", "ros2_cartpole.toml",
     {COMMAND_KEY: "geometry_msgs/Wrench"}, COMMAND_KEY, None),
    ("Odometry state for the cart-pole", "ros2_cartpole.toml",
     {STATE_KEY: "nav_msgs/Odometry"}, STATE_KEY, {STATE_KEY: "sensor_msgs/JointState"}),
    ("one joint for the cart-pole's four states", "ros2_cartpole.toml",
     {"state_joints": ["cart"]}, "state_joints", None),
    ("Wrench command for the kinematic unicycle", "ros2_kinematic.toml",
     {COMMAND_KEY: "geometry_msgs/Wrench"}, COMMAND_KEY, {COMMAND_KEY: "geometry_msgs/Twist"}),
]


def refused(ctx, label, base, ros2, key, i):
    path, _ = write_config(ctx, base, {"ros2": ros2}, name=f"bad{i}.toml")
    try:
        p = subprocess.run([RHCD, "run", "--config", path], capture_output=True,
                           text=True, timeout=20)
    except subprocess.TimeoutExpired:
        require(False, f"{label}: rhcd run did not refuse the config within 20 s")
    lines = [ln for ln in (p.stdout + p.stderr).splitlines() if ln.strip()]
    naming = [ln for ln in lines if f"ros2.{key}" in ln]
    note(ctx, f"{label}: exit {p.returncode}, {len(lines)} line(s): {lines[-1] if lines else ''}")
    require(p.returncode == 78, f"{label}: rhcd run exited {p.returncode}, not 78 "
                                f"({lines[-1] if lines else 'no output'})")
    require(len(naming) == 1, f"{label}: {len(naming)} lines name ros2.{key}: {lines}")
    others = [ln for ln in lines if ln not in naming and not ln.lstrip().startswith("config")]
    require(not others, f"{label}: more than one line of refusal: {lines}")


def starts(ctx, label, base, ros2, i):
    """The control: still running after 3 s (no robot needed), stopped by SIGTERM."""
    path, cfg = write_config(ctx, base, {"ros2": ros2}, name=f"good{i}.toml")
    d = Daemon(ctx, path, cfg, name=f"control{i}")
    time.sleep(3.0)
    d.alive()
    d.proc.send_signal(signal.SIGTERM)
    try:
        rc = d.proc.wait(15)
    except subprocess.TimeoutExpired:
        require(False, f"control for {label} ({ros2}): no exit within 15 s of SIGTERM")
    require(rc == 0, f"control for {label} ({ros2}): exit {rc} at SIGTERM")


def body(ctx):
    n_controls = 0
    for i, (label, base, ros2, key, control) in enumerate(CASES):
        refused(ctx, label, base, ros2, key, i)
        if control is not None:
            starts(ctx, label, base, control, i)
            n_controls += 1
    return f"{len(CASES)} misfits refused (exit 78, one line naming the key), {n_controls} controls started"


if __name__ == "__main__":
    main("wrong_model", body)
