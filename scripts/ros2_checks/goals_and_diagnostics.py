"""Goals from goal_pose and health on /diagnostics (docs/ros2.md).

- A geometry_msgs/PoseStamped in the configured frame moves the set point:
  `ctl stats` shows it within two sampling periods of its publication (as a
  `ctl setpoint` does, docs/protocol.md), the --record trace switches at the
  first tick run at or after a sampling boundary t_k = k·h, and the robot
  reaches it.
- Goals in a frame with no transform to the configured one (nothing is
  published on /tf here), with NaN or inf, or outside `safety.max_state`, are
  refused: each counted in `ros2_rejected`, the set point unchanged.
- /diagnostics carries a DiagnosticArray with one status `rhcd: controller`,
  hardware_id `rhcd`, level OK in steady state, and the summary's keys.
- At `ctl stop` the last command published is zero.
"""

import math
import time

import bus
import msgs
import observer
import scenario
from common import CheckFailed, main, note, require

GOAL1 = (1.0, 0.6)
GOAL2 = (0.4, -0.5)
SLACK = 0.03  # s: the stats poll (5 ms), a ctl round trip and DDS delivery


def setpoint(d):
    s = d.stats()
    return (s["r_x"], s["r_y"])


def same(a, b, eps=1e-9):
    return abs(a[0] - b[0]) <= eps and abs(a[1] - b[1]) <= eps


def send_goal(ctx, d, w, keys, goal, h):
    """Publish a goal; the seconds until ctl stats shows it as the set point."""
    t0 = time.monotonic()
    w.write(scenario.goal_msg(keys, *goal))
    while time.monotonic() - t0 < 2 * h + 1.0:
        if same(setpoint(d), goal):
            lat = time.monotonic() - t0
            note(ctx, f"goal {goal}: set point in ctl stats after {lat * 1e3:.1f} ms (h = {h} s)")
            require(lat <= 2 * h + SLACK,
                    f"goal {goal} became the set point {lat * 1e3:.0f} ms after publication, "
                    f"over 2h + {SLACK * 1e3:.0f} ms = {(2 * h + SLACK) * 1e3:.0f} ms")
            return lat
        time.sleep(0.005)
    raise CheckFailed(f"goal {goal} on goal_pose never became the set point "
                      f"(ctl stats r = {setpoint(d)})")


def bad_goals(ctx, d, w, keys, h, held):
    cases = [
        ("frame map", dict(frame="map"), (1.5, -0.5)),
        ("empty frame", dict(frame=""), (1.5, -0.5)),
        ("NaN x", {}, (math.nan, 0.3)),
        ("inf y", {}, (0.3, math.inf)),
        ("x = 1e308", {}, (1e308, 0.0)),
    ]
    for label, kw, (x, y) in cases:
        before = d.stats()
        w.write(scenario.goal_msg(keys, x, y, **kw))
        time.sleep(2.5 * h)
        after = d.stats()
        moved = {k: after[k] - before[k] for k in after
                 if isinstance(after.get(k), int) and isinstance(before.get(k), int)
                 and k.endswith(("rejected", "refused")) and after[k] != before[k]}
        require(same((after["r_x"], after["r_y"]), held),
                f"goal with {label} moved the set point to ({after['r_x']}, {after['r_y']})")
        dr = after["ros2_rejected"] - before["ros2_rejected"]
        require(dr == 1, f"goal with {label}: ros2_rejected went up by {dr}, not 1 "
                         f"(counters that moved: {moved})")
    note(ctx, f"{len(cases)} bad goals refused, each counted once in ros2_rejected")
    return len(cases)


def values_of(array):
    return {kv.key: kv.value for kv in array.status[0].values}


def diagnostics_ok(ctx, rd, stats_keys):
    arrays = [s for s in rd.take(N=1000) if s.sample_info.valid_data]
    require(len(arrays) >= 2, f"{len(arrays)} DiagnosticArray received in the steady state")
    last = arrays[-1]
    require(len(last.status) == 1, f"a DiagnosticArray with {len(last.status)} statuses, not 1")
    st = last.status[0]
    require(st.name == "rhcd: controller", f"diagnostic status name {st.name!r}")
    # the node's name, or its fully qualified name
    require(st.hardware_id in ("rhcd", "/rhcd"),
            f"diagnostic hardware_id {st.hardware_id!r}, not the node name")
    # OK, or WARN for stale samples alone (more than 1 % of ticks without a
    # new state, docs/ros2.md): this robot is Python at 1 kHz on a shared
    # machine and may be late itself; a miss, an unconverged plan or ERROR
    # is the daemon's and fails.
    stale_only = (st.level == msgs.DiagnosticStatus.WARN
                  and st.message.startswith("0 deadline misses, 0 unconverged plans,"))
    require(st.level == msgs.DiagnosticStatus.OK or stale_only,
            f"diagnostic level {st.level} in the steady state ({st.message!r})")
    require(st.message and "\n" not in st.message, f"diagnostic message {st.message!r}")
    keys = {kv.key for kv in st.values}
    want = {"ros2_messages_in", "ros2_rejected", "link_losses",
            "ros2_round_trip_p50_us", "ros2_round_trip_p99_us"}
    require(want <= keys, f"diagnostic values lack {sorted(want - keys)}")
    # the verdict may be the message rather than a value
    verdict_in_message = st.message.startswith(("healthy", "degraded:", "failed:"))
    require("verdict" in keys or verdict_in_message,
            f"the verdict is neither a diagnostic value nor the message ({st.message!r})")
    missing = sorted(k for k in stats_keys if k not in keys and k not in ("kind", "verdict"))
    require(not missing, f"diagnostic values lack summary keys {missing}")
    vals = values_of(last)
    n = [int(float(values_of(a)["ros2_messages_in"])) for a in arrays[-2:]]
    require(n[1] > n[0], f"ros2_messages_in in /diagnostics did not grow: {n}")
    note(ctx, f"{len(arrays)} DiagnosticArray; hardware_id {st.hardware_id!r}, last level {st.level}, message {st.message!r}, "
              f"{len(keys)} values, round trip p50/p99 {vals['ros2_round_trip_p50_us']}/"
              f"{vals['ros2_round_trip_p99_us']} us")
    return len(arrays)


def boundary_switch(ctx, d, goal, h, tick):
    """The record's first tick regulating to goal is the first tick the fast
    loop ran at or after a boundary k·h: a boundary lies between it and the
    record before it. (The record has a row per tick run; a tick the loop
    slept through, on a host that stalls it, has none, so the first row after
    a boundary may come a few ticks after it.)"""
    rows = d.record_rows()
    first = next((i for i, r in enumerate(rows) if same((r["r_x"], r["r_y"]), goal)), None)
    require(first is not None, f"the --record trace never shows the set point {goal}")
    require(first > 0, f"the --record trace shows the set point {goal} from its first row")
    t, before = rows[first]["t"], rows[first - 1]["t"]
    k = math.floor(t / h + tick / (2 * h))
    require(before < k * h - tick / 2 <= t,
            f"the set point {goal} appears in the trace at t = {t:.4f} s (the row before at "
            f"{before:.4f} s), with no sampling boundary between them (h = {h} s)")
    late = round((t - k * h) / tick)
    note(ctx, f"trace: set point {goal} from t = {t:.4f} s = {k}·h" + (f" + {late} ticks slept through" if late else ""))


def body(ctx):
    s = scenario.start(ctx, record=True)
    d, keys, cfg = s["daemon"], s["keys"], s["cfg"]
    h = cfg["control"]["sampling_period"]
    tick = cfg["control"].get("tick", 0.001)
    b = bus.Bus(namespace=keys["namespace"])
    rd = b.reader(keys["diagnostics_topic"], msgs.DiagnosticArray, bus.RELIABLE_DEEP)
    w = b.writer(keys["goal_topic"], msgs.PoseStamped, msgs.RELIABLE_LAST)
    require(bus.wait_matched(w, 10), "the daemon's goal reader did not match a goal_pose writer")
    require(bus.wait_matched(rd, 10), "no /diagnostics writer matched")
    time.sleep(3.5)  # steady state: three summaries at rest
    stats = d.stats()
    n_diag = diagnostics_ok(ctx, rd, stats.keys())

    send_goal(ctx, d, w, keys, GOAL1, h)
    scenario.reach(ctx, s["status"], GOAL1, daemon=d)
    bad = bad_goals(ctx, d, w, keys, h, GOAL1)
    send_goal(ctx, d, w, keys, GOAL2, h)
    scenario.reach(ctx, s["status"], GOAL2, daemon=d)
    final = d.stats()
    require(final["ros2_rejected"] == bad,
            f"ros2_rejected = {final['ros2_rejected']} with {bad} bad goals and a clean robot")
    t_stop = time.time_ns()
    rc = d.stop()
    require(rc == 0, f"rhcd exited {rc} at ctl stop")
    boundary_switch(ctx, d, GOAL1, h, tick)  # the record is whole once rhcd has exited
    boundary_switch(ctx, d, GOAL2, h, tick)
    time.sleep(0.3)
    scenario.stop_observer(ctx, s["observer"], s["observer_out"])
    rows = observer.load(s["observer_out"])
    require(rows, "the observer saw no command")
    require(all(r["finite"] for r in rows), "a non-finite command was published")
    moving = [r for r in rows if r["u"] != [0.0, 0.0]]
    require(len(moving) > 100, f"only {len(moving)} non-zero commands while moving to two goals")
    frames = {r["frame"] for r in rows}
    require(frames == {keys["child_frame_id"]},
            f"TwistStamped header.frame_id {sorted(frames)}, not {keys['child_frame_id']!r}")
    require(all(r["rest_zero"] for r in rows), "a Twist field other than linear.x, angular.z not 0")
    foreign = [r["stamp"] for r in moving if r["stamp"] % 10 != 3 or r["stamp"] > r["t"]]
    require(not foreign, f"{len(foreign)} commands whose header.stamp is no state the robot "
                         f"sent before them (first {foreign[:1]})")
    last = rows[-1]
    require(last["u"] == [0.0, 0.0],
            f"no zero command at ctl stop: the last one observed, {last['u']}, was published "
            f"{(last['t'] - t_stop) / 1e6:+.1f} ms from the stop")
    return (f"2 goals followed, {bad} bad goals refused, {n_diag} diagnostics OK, "
            f"{len(rows)} commands observed, stamped with the states they answer, zero at exit")


if __name__ == "__main__":
    main("goals_and_diagnostics", body)
