"""The MuJoCo unicycle robot's physics and placement, shared by the robot on
the UDP link (mujoco_plant.py) and the one on ROS 2 (scripts/ros2/
mujoco_robot.py): the same model, the same initial pose, the same stepping on
absolute deadlines and the same trace, whatever carries the state and the
inputs.
"""

import math
import os
import sys
import time
import tomllib

import mujoco

HERE = os.path.dirname(os.path.abspath(__file__))
MODEL_XML = os.path.join(HERE, "unicycle.xml")


def load_config(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def robot_table(cfg, who="mujoco robot"):
    """The unicycle the config describes: [plant.robot] of an external plant,
    [plant] otherwise; exits unless both the model and the robot are the
    unicycle."""
    plant = cfg["plant"]
    robot = plant["robot"] if plant["kind"] in ("external", "ros2") and "robot" in plant else plant
    if robot.get("kind") != "unicycle" or cfg.get("model", {}).get("kind") != "unicycle":
        sys.exit(f"{who}: needs model.kind = unicycle and a unicycle robot")
    return robot


def initial_pose(robot):
    """The body state (x, y, theta, v, omega) whose output point is initial_state."""
    px, vx, py, vy = robot["initial_state"]
    th, la = robot["theta0"], robot["la"]
    c, s = math.cos(th), math.sin(th)
    v = vx * c + vy * s
    omega = (-vx * s + vy * c) / la
    return px - la * c, py - la * s, th, v, omega


def place(rt, who="mujoco robot"):
    """Placed like rhcd's own plant thread ([realtime]'s plant_core and
    plant_priority, defaults 1 and 70): a robot must keep its period however
    busy the machine is. What the OS refuses is a warning."""
    try:
        if rt.get("pin", True):
            os.sched_setaffinity(0, {rt.get("plant_core", 1)})
        priority = rt.get("plant_priority", 70)
        if priority > 0:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except OSError as e:
        print(f"{who}: real-time placement refused ({e}); running unplaced", file=sys.stderr)


class UnicycleSim:
    """MuJoCo's unicycle with the config's mass and yaw inertia, stepped at
    the tick, starting from the config's initial pose."""

    def __init__(self, robot, tick, model_path=MODEL_XML):
        self.model = mujoco.MjModel.from_xml_path(model_path)
        self.model.opt.timestep = tick
        chassis = self.model.body("chassis").id
        self.model.body_mass[chassis] = robot["mass"]
        self.model.body_inertia[chassis][2] = robot["inertia"]
        self.data = mujoco.MjData(self.model)
        x, y, th, v, omega = initial_pose(robot)
        self.data.qpos[:] = [x, y, th]
        self.data.qvel[:] = [v * math.cos(th), v * math.sin(th), omega]
        mujoco.mj_forward(self.model, self.data)
        self.f_id = self.model.actuator("F").id
        self.tau_id = self.model.actuator("tau").id

    def state(self):
        """(x, y, theta, v, omega): the axle's midpoint, theta continuous
        (MuJoCo's hinge angle is never wrapped), v along the heading."""
        q, qd = self.data.qpos, self.data.qvel
        th = q[2]
        v = qd[0] * math.cos(th) + qd[1] * math.sin(th)
        return float(q[0]), float(q[1]), float(th), float(v), float(qd[2])

    def apply(self, u):
        """Holds the inputs (F, tau) until the next call."""
        self.data.ctrl[self.f_id], self.data.ctrl[self.tau_id] = u

    def step(self, count=1):
        for _ in range(count):
            mujoco.mj_step(self.model, self.data)


class Clock:
    """Absolute deadlines every period from the start: tick n is due at
    epoch + n * period, and a late tick catches up in whole steps (the
    physics never runs slower than real time, it steps several times)."""

    def __init__(self, tick, duration):
        self.period = round(tick * 1e9)
        self.epoch = time.monotonic_ns()
        self.end = self.epoch + round(duration * 1e9)
        self.n = 0

    def running(self):
        return time.monotonic_ns() < self.end

    def deadline(self):
        return self.epoch + (self.n + 1) * self.period

    def advance(self, now):
        """The number of steps due at now (at least 1), counted as done."""
        due = max((now - self.epoch) // self.period, self.n + 1)
        steps, self.n = due - self.n, due
        return steps


class Trace:
    """The robot's CSV trace: t, state, input applied, input age, stop."""

    HEADER = "t,x,y,theta,v,omega,F,tau,input_age,stop\n"

    def __init__(self, path):
        self.file = open(path, "w") if path else None
        if self.file:
            self.file.write(self.HEADER)

    def row(self, t, state, u, age_s, stop):
        if self.file:
            age = "" if age_s is None else age_s
            self.file.write(",".join(map(str, (t, *state, *u, age, int(stop)))) + "\n")

    def close(self):
        if self.file:
            self.file.close()


def quantile_us(sorted_ns, q):
    """The q-quantile of sorted nanoseconds, in microseconds (0 when empty)."""
    if not sorted_ns:
        return 0.0
    return sorted_ns[min(len(sorted_ns) - 1, int(q * len(sorted_ns)))] / 1e3
