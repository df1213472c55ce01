"""A cart-pole integrated in Python (RK4, the acados example's equations with
`rhcd models`' parameters), a ROS 2 robot for the JointState checks: it
publishes sensor_msgs/JointState (joints "cart", a prismatic p in m, and
"pole", a revolute theta in rad from upright) every tick and applies the newest
std_msgs/Float64MultiArray force, zeroed when none has come for its timeout.

With --inject it sends malformed JointStates in place of good ones (KINDS:
whether docs/ros2.md has the daemon refuse, accept or either). Status as JSON
to --status every 50 ms, with how long the pole has been up.
"""

import argparse
import gc
import math
import time

import bus
import msgs
from common import write_json

M, m, L, G = 1.0, 0.1, 0.8, 9.81
FMAX = 80.0

KINDS = {
    "missing_name": "refuse",   # only "cart"
    "renamed": "refuse",        # "cart", "pole_joint"
    "short_position": "refuse",  # two names, one position
    "short_velocity": "refuse",  # two names, one velocity
    "no_velocity": "refuse",    # two names, no velocity at all
    "nan_position": "refuse",   # the pole's angle NaN
    "big_velocity": "refuse",   # the pole's rate 1e308
    "inf_position": "refuse",   # the cart's position +inf
    "replay": "refuse",         # the previous good state again
    "extra_name": "accept",     # a third joint "wheel" first: ignored
    "reordered": "accept",      # "pole", "cart": found by name
    "nan_unused": "either",     # the extra joint's position NaN (not a used field)
    "nan_effort": "either",     # effort NaN (effort is not used)
}


def deriv(s, F):
    p, th, v, w = s
    c, sn = math.cos(th), math.sin(th)
    den = M + m - m * c * c
    vd = (-m * L * sn * w * w + m * G * c * sn + F) / den
    wd = (-m * L * c * sn * w * w + F * c + (M + m) * G * sn) / (L * den)
    return (v, w, vd, wd)


def rk4(s, F, dt):
    def add(a, b, k):
        return tuple(x + k * y for x, y in zip(a, b))

    k1 = deriv(s, F)
    k2 = deriv(add(s, k1, dt / 2), F)
    k3 = deriv(add(s, k2, dt / 2), F)
    k4 = deriv(add(s, k3, dt), F)
    return tuple(x + dt / 6 * (a + 2 * b + 2 * c + d)
                 for x, a, b, c, d in zip(s, k1, k2, k3, k4))


def joint_state(ns, names, pos, vel, effort=()):
    js = msgs.JointState()
    js.header.stamp = msgs.stamp_from_ns(ns)
    js.name, js.position, js.velocity, js.effort = list(names), list(pos), list(vel), list(effort)
    return js


def message(kind, ns, s, prev):
    p, th, v, w = s
    if kind is None:
        return joint_state(ns, ["cart", "pole"], [p, th], [v, w])
    table = {
        "missing_name": (["cart"], [p], [v]),
        "renamed": (["cart", "pole_joint"], [p, th], [v, w]),
        "short_position": (["cart", "pole"], [p], [v, w]),
        "short_velocity": (["cart", "pole"], [p, th], [v]),
        "no_velocity": (["cart", "pole"], [p, th], []),
        "nan_position": (["cart", "pole"], [p, math.nan], [v, w]),
        "big_velocity": (["cart", "pole"], [p, th], [v, 1e308]),
        "inf_position": (["cart", "pole"], [math.inf, th], [v, w]),
        "extra_name": (["wheel", "cart", "pole"], [0.5, p, th], [0.1, v, w]),
        "reordered": (["pole", "cart"], [th, p], [w, v]),
        "nan_unused": (["cart", "pole", "wheel"], [p, th, math.nan], [v, w, 0.0]),
    }
    if kind == "replay":
        return prev
    if kind == "nan_effort":
        return joint_state(ns, ["cart", "pole"], [p, th], [v, w], [math.nan, 0.0])
    return joint_state(ns, *table[kind])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--status", required=True)
    ap.add_argument("--state", default=f"0,{math.pi},0,0")
    ap.add_argument("--tick", type=float, default=0.001)
    ap.add_argument("--state-topic", default="joint_states")
    ap.add_argument("--command-topic", default="cmd")
    ap.add_argument("--timeout", type=float, default=0.05)
    ap.add_argument("--inject", default="")
    ap.add_argument("--inject-after", type=float, default=0.5)
    ap.add_argument("--inject-every", type=int, default=20)
    ap.add_argument("--inject-count", type=int, default=10)
    a = ap.parse_args()
    stop = bus.Stop()
    s = tuple(map(float, a.state.split(",")))
    b = bus.Bus()
    wr = b.writer(a.state_topic, msgs.JointState, msgs.SENSOR_DATA)
    rd = b.reader(a.command_topic, msgs.Float64MultiArray, bus.RELIABLE_DEEP)
    kinds = [k for k in a.inject.split(",") if k]
    st = {"state": list(s), "sent": 0, "bad": {k: 0 for k in kinds}, "cmds": 0,
          "nonfinite_cmds": 0, "out_of_bounds": 0, "wrong_size": 0, "up_for": 0.0}
    st["matched"] = bus.wait_matched(wr, 10.0)
    write_json(a.status, st)
    F, F_at, last_ns = 0.0, -1e9, 0
    gc.disable()  # a full collection stalls the loop for milliseconds; refcounts free the rest
    t0 = last = nxt = time.monotonic()
    i, last_status, prev, up_since = 0, 0.0, None, None
    while not stop:
        now = time.monotonic()
        for c in rd.take(N=1000):
            st["cmds"] += 1
            if len(c.data) != 1:
                st["wrong_size"] += 1
            elif not math.isfinite(c.data[0]):
                st["nonfinite_cmds"] += 1
            elif abs(c.data[0]) > FMAX + 1e-9:
                st["out_of_bounds"] += 1
            else:
                F, F_at = c.data[0], now
        u = F if now - F_at <= a.timeout else 0.0
        dt = min(now - last, 0.02)
        last = now
        n_sub = max(1, math.ceil(dt / 0.001))
        for _ in range(n_sub):
            s = rk4(s, u, dt / n_sub)
        if math.cos(s[1]) > 0.95:
            up_since = now if up_since is None else up_since
        else:
            up_since = None
        ns = max(time.time_ns(), last_ns + 1)
        last_ns = ns
        kind = None
        if kinds and prev is not None and now - t0 >= a.inject_after and i % a.inject_every == 0:
            todo = [k for k in kinds if st["bad"][k] < a.inject_count]
            if todo:
                kind = todo[(i // a.inject_every) % len(todo)]
        msg = message(kind, ns, s, prev)
        wr.write(msg)
        if kind:
            st["bad"][kind] += 1
        else:
            st["sent"] += 1
            prev = msg
        i += 1
        if now - last_status >= 0.05:
            st.update(state=list(s), up_for=0.0 if up_since is None else now - up_since, t=now)
            write_json(a.status, st)
            last_status = now
        nxt += a.tick
        if nxt < time.monotonic():
            nxt = time.monotonic() + a.tick
        time.sleep(max(0.0, nxt - time.monotonic()))
    st.update(state=list(s), done=True)
    write_json(a.status, st)


if __name__ == "__main__":
    main()
