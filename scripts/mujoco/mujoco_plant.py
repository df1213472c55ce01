#!/usr/bin/env python3
"""A MuJoCo robot on the other end of rhcd's plant link.

Written from docs/protocol.md alone: every tick (control.tick, 1 ms) it steps
MuJoCo on absolute deadlines and sends the unicycle's state (x, y, theta, v,
omega) to the daemon; between deadlines it takes the daemon's inputs (F, tau)
as they arrive. Like a real robot it zeroes its actuators on STOP and when no
input has arrived for the timeout the last one carried.

    python mujoco_plant.py --config config/external.toml --duration 20 --record robot.csv
"""

import argparse
import math
import os
import select
import socket
import struct
import sys
import time
import tomllib

import mujoco

# docs/protocol.md, version 1: little-endian, fixed size.
STATE = struct.Struct("<4sHHQQQ5d")  # magic, version, flags, seq, stamp_ns, rtt_ns, x[5]
INPUT = struct.Struct("<4sHHQQQQ2d")  # magic, version, flags, seq, answers, stamp_ns, timeout_ns, u[2]
VERSION = 1
FLAG_STOP = 1


def robot_table(cfg):
    plant = cfg["plant"]
    robot = plant["robot"] if plant["kind"] == "external" else plant
    if robot["kind"] != "unicycle" or cfg.get("model", {}).get("kind") != "unicycle":
        sys.exit("mujoco_plant.py: needs model.kind = unicycle and a unicycle robot")
    return robot


def initial_pose(robot):
    """The body state (x, y, theta, v, omega) whose output point is initial_state."""
    px, vx, py, vy = robot["initial_state"]
    th, la = robot["theta0"], robot["la"]
    c, s = math.cos(th), math.sin(th)
    v = vx * c + vy * s
    omega = (-vx * s + vy * c) / la
    return px - la * c, py - la * s, th, v, omega


def place(rt):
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
        print(f"mujoco robot: real-time placement refused ({e}); running unplaced", file=sys.stderr)


def decode_input(data):
    """The input datagram's fields, or None when any check of the page fails."""
    if len(data) != INPUT.size:
        return None
    magic, version, flags, seq, answers, stamp, timeout, f, tau = INPUT.unpack(data)
    if magic != b"RHCU" or version != VERSION or flags & ~FLAG_STOP:
        return None
    if not (math.isfinite(f) and math.isfinite(tau)):
        return None
    return seq, answers, stamp, timeout, bool(flags & FLAG_STOP), (f, tau)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", required=True)
    ap.add_argument("--daemon", help="host:port (default: the config's link.listen)")
    ap.add_argument("--duration", type=float, required=True)
    ap.add_argument("--record", help="CSV: t, state, input applied, input age, stop")
    ap.add_argument("--model", default=os.path.join(here, "unicycle.xml"))
    args = ap.parse_args()

    with open(args.config, "rb") as f:
        cfg = tomllib.load(f)
    robot = robot_table(cfg)
    tick = cfg["control"].get("tick", 0.001)
    host, port = (args.daemon or cfg.get("link", {}).get("listen", "127.0.0.1:7600")).rsplit(":", 1)

    place(cfg.get("realtime", {}))
    model = mujoco.MjModel.from_xml_path(args.model)
    model.opt.timestep = tick
    chassis = model.body("chassis").id
    model.body_mass[chassis] = robot["mass"]
    model.body_inertia[chassis][2] = robot["inertia"]
    data = mujoco.MjData(model)
    x, y, th, v, omega = initial_pose(robot)
    data.qpos[:] = [x, y, th]
    data.qvel[:] = [v * math.cos(th), v * math.sin(th), omega]
    mujoco.mj_forward(model, data)
    f_id, tau_id = model.actuator("F").id, model.actuator("tau").id

    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.connect((host, int(port)))
    sock.setblocking(False)

    def state():
        th = data.qpos[2]
        v = data.qvel[0] * math.cos(th) + data.qvel[1] * math.sin(th)
        return data.qpos[0], data.qpos[1], th, v, data.qvel[2]

    def send(seq, rtt_ns):
        try:
            sock.send(STATE.pack(b"RHCS", VERSION, 0, seq, time.monotonic_ns(), rtt_ns, *state()))
        except OSError:
            pass  # no daemon yet, or any more: a robot goes on

    record = open(args.record, "w") if args.record else None
    if record:
        record.write("t,x,y,theta,v,omega,F,tau,input_age,stop\n")

    period = round(tick * 1e9)
    epoch = time.monotonic_ns()
    end = epoch + round(args.duration * 1e9)
    newest_seq, answered, rtt_ns = None, None, 0
    command, command_at = None, None  # (answers, stamp, timeout, stop, u), arrival ns
    rejected = out_of_order = stop_ticks = timeout_ticks = 0
    rtts = []
    n = 0
    send(0, 0)
    while time.monotonic_ns() < end:
        deadline = epoch + (n + 1) * period
        while True:
            now = time.monotonic_ns()
            if now >= deadline:
                break
            readable, _, _ = select.select([sock], [], [], (deadline - now) / 1e9)
            while readable:
                try:
                    datagram = sock.recv(128)
                except (BlockingIOError, ConnectionRefusedError):
                    break
                at = time.monotonic_ns()
                fields = decode_input(datagram)
                if fields is None:
                    rejected += 1
                    continue
                seq, answers, stamp, timeout, stop, u = fields
                if newest_seq is not None and seq <= newest_seq:
                    out_of_order += 1
                    continue
                newest_seq = seq
                if answers != answered:
                    answered, rtt_ns = answers, max(at - stamp, 1)
                    rtts.append(rtt_ns)
                command, command_at = (timeout, stop, u), at
        now = time.monotonic_ns()
        if command is None or now - command_at > command[0]:
            u, timeout_ticks = (0.0, 0.0), timeout_ticks + 1
        elif command[1]:
            u, stop_ticks = (0.0, 0.0), stop_ticks + 1
        else:
            u = command[2]
        data.ctrl[f_id], data.ctrl[tau_id] = u
        due = max((now - epoch) // period, n + 1)
        for _ in range(due - n):
            mujoco.mj_step(model, data)
        n = due
        send(n, rtt_ns)
        if record:
            age = "" if command_at is None else (now - command_at) / 1e9
            stop = int(command is not None and command[1])
            record.write(",".join(map(str, (n * tick, *state(), *u, age, stop))) + "\n")
    if record:
        record.close()
    rtts.sort()
    pick = lambda q: rtts[min(len(rtts) - 1, int(q * len(rtts)))] / 1e3 if rtts else 0.0
    print(
        f"mujoco robot: ticks={n} rejected_datagrams={rejected} out_of_order={out_of_order} "
        f"stop_ticks={stop_ticks} timeout_ticks={timeout_ticks} "
        f"rtt_p50_us={pick(0.5):.1f} rtt_p99_us={pick(0.99):.1f}",
        file=sys.stderr,
    )


if __name__ == "__main__":
    main()
