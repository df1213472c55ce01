#!/usr/bin/env python3
"""A MuJoCo robot on the other end of rhcd's plant link.

Written from docs/protocol.md (version 3) alone: every tick (control.tick,
1 ms) it steps MuJoCo on absolute deadlines and sends the unicycle's state (x,
y of the axle's midpoint, theta continuous, v, omega) to the daemon under its
own random session id; between deadlines it takes the daemon's inputs (F, tau)
as they arrive: for its session, of the daemon run that session follows (the
first whose input names it, echoed in every state; a new session, following
no run, is drawn after 1 s without inputs), signed when link.key_file is set. Like a real robot it zeroes its actuators on STOP and when no input has
arrived for the smaller of the input's timeout and its own link.timeout, and
refuses an input outside control.input_min/input_max, and one answering a state
it measured longer ago than that timeout (held on the way and released late).

    python mujoco_plant.py --config config/external.toml --duration 20 --record robot.csv
"""

import argparse
import hmac
import math
import os
import select
import socket
import struct
import sys
import time

from unicycle_sim import MODEL_XML, Clock, Trace, UnicycleSim, load_config, place, quantile_us, robot_table

# docs/protocol.md, version 3: little-endian, fixed size.
# magic, version, flags, n, m, reserved, model, session, daemon_session, seq,
# stamp_ns, rtt_ns, x[5]
STATE = struct.Struct("<4sHHHHIQQQQQQ5d")
# magic, version, flags, n, m, reserved, model, daemon_session, robot_session,
# seq, answers, stamp_ns, timeout_ns, u[2]
INPUT = struct.Struct("<4sHHHHIQQQQQQQ2d")
VERSION = 3
NEW_SESSION_NS = 1_000_000_000  # no input for this long: a new session
FLAG_STOP, FLAG_MAC = 1, 2
MAC_LEN = 16
N, M = 5, 2


def fnv1a(text):
    """The model id: 64-bit FNV-1a of model.kind."""
    h = 0xCBF29CE484222325
    for b in text.encode():
        h = ((h ^ b) * 0x100000001B3) % 2**64
    return h


MODEL = fnv1a("unicycle")


def sign(key, body):
    """body with its MAC (HMAC-SHA256, first 16 bytes) when there is a key."""
    return body + hmac.new(key, body, "sha256").digest()[:MAC_LEN] if key else body


def decode_input(data, key):
    """The input datagram's fields, or None when any check of the page fails."""
    body = data[:-MAC_LEN] if key else data
    if len(body) != INPUT.size:
        return None
    fields = INPUT.unpack(body)
    magic, version, flags, n, m, reserved, model = fields[:7]
    dsession, rsession, seq, answers, stamp, timeout, f, tau = fields[7:]
    mac = FLAG_MAC if key else 0
    if magic != b"RHCU" or version != VERSION or flags & ~FLAG_STOP != mac:
        return None
    if (n, m, reserved, model) != (N, M, 0, MODEL):
        return None
    if key and not hmac.compare_digest(sign(key, body), data):
        return None
    if not (math.isfinite(f) and math.isfinite(tau)):
        return None
    return dsession, rsession, seq, answers, stamp, timeout, bool(flags & FLAG_STOP), (f, tau)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", required=True)
    ap.add_argument("--daemon", help="host:port (default: the config's link.listen)")
    ap.add_argument("--duration", type=float, required=True)
    ap.add_argument("--record", help="CSV: t, state, input applied, input age, stop")
    ap.add_argument("--model", default=MODEL_XML)
    args = ap.parse_args()

    cfg = load_config(args.config)
    robot = robot_table(cfg)
    tick = cfg["control"].get("tick", 0.001)
    link = cfg.get("link", {})
    key = open(link["key_file"], "rb").read() if "key_file" in link else None
    own_timeout = round(link.get("timeout", 0.02) * 1e9)
    lo = cfg["control"].get("input_min", [-math.inf] * M)
    hi = cfg["control"].get("input_max", [math.inf] * M)
    new_id = lambda: int.from_bytes(os.urandom(8), "little") | 1  # this robot's, never 0
    host, port = (args.daemon or cfg.get("link", {}).get("listen", "127.0.0.1:7600")).rsplit(":", 1)

    place(cfg.get("realtime", {}))
    sim = UnicycleSim(robot, tick, args.model)

    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.connect((host, int(port)))
    sock.setblocking(False)

    flags = FLAG_MAC if key else 0

    def send(seq, rtt_ns):
        now = time.monotonic_ns()
        body = STATE.pack(
            b"RHCS", VERSION, flags, N, M, 0, MODEL, session, daemon or 0, seq, now, rtt_ns, *sim.state()
        )
        try:
            sock.send(sign(key, body))
        except OSError:
            pass  # no daemon yet, or any more: a robot goes on

    trace = Trace(args.record)
    clock = Clock(tick, args.duration)
    session, drawn_at = new_id(), time.monotonic_ns()
    daemon, newest_seq, answered, rtt_ns = None, None, None, 0
    command, command_at = None, None  # (timeout, stop, u), arrival ns
    rejected = out_of_order = late = stop_ticks = timeout_ticks = 0
    rtts = []
    send(0, 0)
    while clock.running():
        deadline = clock.deadline()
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
                fields = decode_input(datagram, key)
                if fields is None or fields[1] != session:
                    rejected += 1
                    continue
                dsession, _, seq, answers, stamp, timeout, stop, u = fields
                if not all(l <= v <= h for l, v, h in zip(lo, u, hi)):
                    rejected += 1
                    continue
                if at - stamp > min(timeout, own_timeout):
                    late += 1  # it answers a state older than its timeout: held, or replayed
                    continue
                if daemon is None:  # the run this session follows
                    daemon = dsession
                if dsession != daemon:  # another run's input: a replay
                    rejected += 1
                    continue
                if newest_seq is not None and seq <= newest_seq:
                    out_of_order += 1
                    continue
                newest_seq = seq
                if answers != answered:
                    answered, rtt_ns = answers, max(at - stamp, 1)
                    rtts.append(rtt_ns)
                command, command_at = (timeout, stop, u), at
        now = time.monotonic_ns()
        if now - max(command_at or 0, drawn_at) > NEW_SESSION_NS:
            # Given up, or the daemon restarted: a new session follows the next run.
            session, drawn_at, daemon, newest_seq = new_id(), now, None, None
        if command is None or now - command_at > min(command[0], own_timeout):
            u, timeout_ticks = (0.0, 0.0), timeout_ticks + 1
        elif command[1]:
            u, stop_ticks = (0.0, 0.0), stop_ticks + 1
        else:
            u = command[2]
        sim.apply(u)
        sim.step(clock.advance(now))
        send(clock.n, rtt_ns)
        age = None if command_at is None else (now - command_at) / 1e9
        trace.row(clock.n * tick, sim.state(), u, age, command is not None and command[1])
    trace.close()
    rtts.sort()
    print(
        f"mujoco robot: ticks={clock.n} rejected_datagrams={rejected} out_of_order={out_of_order} "
        f"late_inputs={late} stop_ticks={stop_ticks} timeout_ticks={timeout_ticks} "
        f"rtt_p50_us={quantile_us(rtts, 0.5):.1f} rtt_p99_us={quantile_us(rtts, 0.99):.1f}",
        file=sys.stderr,
    )


if __name__ == "__main__":
    main()
