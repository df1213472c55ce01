#!/usr/bin/env python3
"""A minimal robot for rhcd's plant link, version 3 (docs/protocol.md), with
Python's standard library only: a point of unit mass in the plane (model.kind =
"double_integrator": state px, vx, py, vy; input the accelerations u1, u2),
integrated every tick (--tick: control.tick, 1 ms by default). It prints its
last state when it ends, and exits 1 with one line on stderr when no input
came: a daemon refuses states that are not its model's without a reply, so
silence is all a robot sees of it. Its daemon: config/minimal_robot.toml.

    python3 docs/minimal_robot.py --daemon 127.0.0.1:7600 --duration 10 --tick 0.005 [--key-file KEY]
"""
import argparse, hmac, math, os, select, socket, struct, sys, time

ap = argparse.ArgumentParser()
ap.add_argument("--daemon", default="127.0.0.1:7600")
ap.add_argument("--duration", type=float, default=5.0)
ap.add_argument("--key-file")
ap.add_argument("--start", default="1.0,0.0,-1.0,0.0", help="px,vx,py,vy")
ap.add_argument("--tick", type=float, default=0.001, help="control.tick, s")
a = ap.parse_args()
key = open(a.key_file, "rb").read() if a.key_file else None

def fnv1a(s):  # the model id: FNV-1a 64 of model.kind
    h = 0xCBF29CE484222325
    for b in s.encode():
        h = ((h ^ b) * 0x100000001B3) % 2**64
    return h

TICK = round(a.tick * 1e9)
# Our own input timeout: 20 ms, or 3 of our periods when longer (the daemon's
# link.timeout default for a robot of this rate), so a slow robot does not
# refuse the daemon's inputs as late.
N, M, MODEL, TIMEOUT = 4, 2, fnv1a("double_integrator"), max(20_000_000, 3 * TICK)
HEAD = struct.Struct("<4sHHHHIQ")  # magic, version, flags, n, m, reserved, model
FLAG_STOP, FLAG_MAC = 1, 2 if key else 0

def seal(body):
    return body + hmac.new(key, body, "sha256").digest()[:16] if key else body

def decode(d):  # an input's (daemon_session, robot_session, seq, stop, u, timeout, stamp, answers) or None
    body, mac = (d[:-16], d[-16:]) if key else (d, b"")
    if len(body) != HEAD.size + 48 + 8 * M:
        return None
    magic, ver, flags, n, m, _, model = HEAD.unpack_from(body)
    if (magic, ver, n, m, model) != (b"RHCU", 3, N, M, MODEL) or flags & ~FLAG_STOP != FLAG_MAC:
        return None
    if key and not hmac.compare_digest(mac, seal(body)[-16:]):
        return None
    dsess, rsess, seq, answers, stamp, timeout = struct.unpack_from("<6Q", body, 24)
    u = struct.unpack_from(f"<{M}d", body, 72)
    if not all(map(math.isfinite, u)):
        return None
    return dsess, rsess, seq, bool(flags & FLAG_STOP), u, min(timeout, TIMEOUT), stamp, answers

host, port = a.daemon.rsplit(":", 1)
sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
sock.connect((host, int(port)))  # only the daemon's datagrams reach us
new_id = lambda: int.from_bytes(os.urandom(8), "little") | 1  # ours, never 0
session, drawn_at = new_id(), time.monotonic_ns()
x = [float(v) for v in a.start.split(",")]
u, got_at, timeout, daemon, newest = (0.0, 0.0), None, TIMEOUT, None, 0
refused_at, heard = 0, 0  # ticks: the last one told "nothing listens" (ICMP); most between two
k, epoch = 0, time.monotonic_ns()
for k in range(1, int(a.duration * 1e9 / TICK) + 1):
    head = HEAD.pack(b"RHCS", 3, FLAG_MAC, N, M, 0, MODEL)
    state = struct.pack("<5Q4d", session, daemon or 0, k, time.monotonic_ns(), 0, *x)
    try:
        sock.send(seal(head + state))
    except ConnectionRefusedError:  # no daemon yet: go on
        refused_at, heard = k, max(heard, k - refused_at)
    except OSError:
        pass
    while (wait := epoch + k * TICK - time.monotonic_ns()) > 0:
        if not select.select([sock], [], [], wait / 1e9)[0]:
            break
        try:
            i = decode(sock.recv(256))
        except ConnectionRefusedError:
            refused_at, heard = k, max(heard, k - refused_at)
            continue
        except OSError:
            continue
        if i is None or i[1] != session:
            continue  # malformed, or for another robot
        now = time.monotonic_ns()
        if i[7] > k or i[6] > now:
            continue  # it answers a state we never sent: one forged in our name
        if now - i[6] > i[5]:
            continue  # it answers a state older than its timeout: held on the way, or replayed
        if daemon is None:  # the daemon run this session follows, echoed
            daemon = i[0]
        if i[0] != daemon:
            continue  # another run's input (a replay): a new run gets a new session
        if i[2] <= newest:
            continue  # a duplicate or reordered input
        newest, got_at, timeout = i[2], now, i[5]
        u = (0.0, 0.0) if i[3] else i[4]
    if got_at is None or time.monotonic_ns() - got_at > timeout:
        u = (0.0, 0.0)  # the daemon is silent: zero the actuators
    if time.monotonic_ns() - max(got_at or 0, drawn_at) > 1e9:  # no input for 1 s: our
        session, drawn_at = new_id(), time.monotonic_ns()  # session may be given up,
        daemon, newest = None, 0  # or its daemon ended: follow the next run
    dt = TICK / 1e9
    x = [x[0] + dt * x[1], x[1] + dt * u[0], x[2] + dt * x[3], x[3] + dt * u[1]]
print(",".join(f"{v:.6f}" for v in x))
if got_at is None:  # a daemon that refuses our states says why in its log only
    why = (f"nothing listens at {a.daemon}" if max(heard, k - refused_at) < 20 else
           f"the daemon at {a.daemon} refused our states (another model than double_integrator, "
           f"{N} states and {M} inputs, or another key); its log says why")
    sys.exit(f"minimal_robot: no input in {a.duration:g} s: {why}")
