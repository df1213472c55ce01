#!/usr/bin/env python3
"""A cart-pole robot as a ROS 2 participant (Cyclone DDS), like a
ros2_control robot with a joint_state_broadcaster and a
forward_command_controller for effort.

Written from docs/ros2.md, docs/protocol.md (the cart-pole's state, signs and
units) and the ROS 2 message definitions alone. Every tick (control.tick,
1 ms, on absolute deadlines) it integrates the cart-pole by classical RK4 and
publishes sensor_msgs/JointState on the state topic (ros2.state_topic):
names ros2.state_joints (["cart", "pole"]), position [p, theta], velocity
[v, omega], effort [F applied, 0], header.stamp from the system clock,
strictly growing. It applies the newest std_msgs/Float64MultiArray from the
command topic (ros2.command_topic: a forward_command_controller's
"effort_controller/commands" in config/ros2_cartpole.toml), data = [F],
and zeroes F when none has come for its watchdog's timeout (link.timeout,
20 ms), or refuses one outside control.input_min/input_max.

theta is measured from upright (0 up, pi hanging), positive
counter-clockwise with p growing to the right, and accumulates (never
wrapped); F pushes the cart towards +p.

    python cartpole_robot.py --config config/ros2_cartpole.toml --duration 5 --record robot.csv
"""

import argparse
import math
import sys
import time

import robot_common as rc  # sets the path to scripts/mujoco first
import dds
import msgs
from unicycle_sim import Clock, load_config, place

# The cart-pole's parameters (`rhcd models`): acados' pendulum on a cart.
DEFAULTS = {"cart_mass": 1.0, "pole_mass": 0.1, "length": 0.8, "gravity": 9.81}


def parameters(cfg):
    """The true robot's: [plant]'s (or [plant.robot]'s) keys over [model]'s
    over the defaults, as the daemon's own cart-pole plant reads them."""
    plant = cfg.get("plant", {})
    robot = plant.get("robot", plant)
    p = dict(DEFAULTS)
    for table in (cfg.get("model", {}), robot):
        p.update({k: float(v) for k, v in table.items() if k in DEFAULTS})
    return p, robot.get("initial_state", [0.0, math.pi, 0.0, 0.0])


def ode(x, f, par):
    """d/dt (p, theta, v, omega) under the force f on the cart."""
    _, th, v, om = x
    mc, m, l, g = par["cart_mass"], par["pole_mass"], par["length"], par["gravity"]
    s, c = math.sin(th), math.cos(th)
    den = mc + m - m * c * c
    dv = (-m * l * s * om * om + m * g * c * s + f) / den
    dom = (-m * l * c * s * om * om + f * c + (mc + m) * g * s) / (l * den)
    return (v, om, dv, dom)


def rk4(x, f, dt, par):
    def at(k, h):
        return tuple(xi + h * ki for xi, ki in zip(x, k))

    k1 = ode(x, f, par)
    k2 = ode(at(k1, dt / 2), f, par)
    k3 = ode(at(k2, dt / 2), f, par)
    k4 = ode(at(k3, dt), f, par)
    return tuple(xi + dt / 6 * (a + 2 * b + 2 * c + d) for xi, a, b, c, d in zip(x, k1, k2, k3, k4))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", required=True)
    ap.add_argument("--duration", type=float, required=True)
    ap.add_argument("--record", help="CSV: t, p, theta, v, omega, F applied, input age")
    args = ap.parse_args()

    cfg = load_config(args.config)
    if cfg.get("model", {}).get("kind") != "cartpole":
        sys.exit("cartpole_robot.py: needs model.kind = cartpole")
    keys = rc.ros2_keys(cfg)
    keys.setdefault("state_joints", ["cart", "pole"])
    tick = cfg["control"].get("tick", 0.001)
    par, x = parameters(cfg)
    x = tuple(float(v) for v in x)
    lo, hi = rc.bounds(cfg, 1)
    watchdog = rc.Watchdog(1, cfg.get("link", {}).get("timeout", 0.02))

    place(cfg.get("realtime", {}), "cartpole_robot.py")
    node = dds.Node(dds.domain_id(cfg), keys["namespace"])
    states = node.writer(keys["state_topic"], msgs.JointState, rc.state_qos(keys))
    commands = node.reader(keys["command_topic"], msgs.Float64MultiArray, rc.command_qos(keys))
    stamps = rc.Stamps()
    names = list(keys["state_joints"])

    def publish(f):
        msg = msgs.JointState(name=names, position=[x[0], x[1]], velocity=[x[2], x[3]], effort=[f, 0.0])
        msg.header.stamp = msgs.stamp_from_ns(stamps.next())
        states.write(msg)

    record = open(args.record, "w") if args.record else None
    if record:
        record.write("t,p,theta,v,omega,F,input_age\n")
    rc.realtime_heap()
    clock = Clock(tick, args.duration)
    received = rejected = laid_out = 0
    publish(0.0)
    while clock.running():
        deadline = clock.deadline()
        while commands.wait(deadline):
            for msg, at in commands.take():
                u = tuple(msg.data)
                # docs/ros2.md: "layout empty".
                laid_out += bool(msg.layout.dim or msg.layout.data_offset)
                if len(u) != 1 or not rc.acceptable(u, lo, hi):
                    rejected += 1
                    continue
                received += 1
                watchdog.update(u, at)
        now = time.monotonic_ns()
        (f,) = watchdog.applied(now)
        for _ in range(clock.advance(now)):
            x = rk4(x, f, tick, par)
        publish(f)
        if record:
            age = watchdog.age_s(now)
            record.write(",".join(map(str, (clock.n * tick, *x, f, "" if age is None else age))) + "\n")
    if record:
        record.close()
    print(
        f"cartpole_robot.py: ticks={clock.n} commands={received} rejected={rejected} "
        f"timeout_ticks={watchdog.timeout_ticks} nonempty_layouts={laid_out} "
        f"final p={x[0]:.3f} theta={x[1]:.3f}",
        file=sys.stderr,
    )


if __name__ == "__main__":
    main()
