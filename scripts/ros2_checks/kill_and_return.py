"""kill -9 of the robot, and a new robot process taking its place.

Robot A (stamps = 3 mod 10 ns) drives to a set point; robot B (stamps = 7 mod
10 ns), a separate process whose writer has been discovered already, waits.
At t_kill, A is killed with SIGKILL and B starts publishing from A's last pose
at once. From docs/ros2.md ("Which messages count", "Safe state and loss"):

- the daemon trips to its safe state within `safety.max_sample_age` (+ TOL)
  of A's last state and publishes a zero command every tick while it lasts;
- B's states are refused until twice `max_sample_age` of silence from A, so
  no command answers a B state (by its stamp) before t_kill + 2·age;
- then B is adopted, control resumes (non-zero commands answering B's
  states) and the robot reaches the set point; `link_losses` is 1.
Before that, A is frozen (SIGSTOP) for 2.5 s and thawed with no other
publisher about: /diagnostics says ERROR meanwhile, then A's own states are
taken again and control resumes.

TOL = 10 ms: the age is counted in whole fast-loop ticks after the last sample
the loop saw (round(age/tick) ticks, and "more than n" adds one: 2 ticks), the
loop runs half a tick after the sample's arrival (1 tick with the arrival's
own DDS delivery), and a few ms for the daemon's own late wake-ups on a
loaded 2-core machine (its loop latency p99.9 is of that order). A late
Python wake-up of A only moves its last state before the kill, and the trip
earlier.
Times of the daemon's commands are their DDS source timestamps (its clock,
the same host's CLOCK_REALTIME as t_kill; observer.load falls back to the
arrival time).
"""

import os
import signal
import time

import bus
import msgs
import observer
import scenario
from common import main, note, read_json, require, wait_for

TOL = 0.010
FREEZE = 2.5  # s: two summaries (one a second) fall inside
GOAL = (1.2, 0.8)


def pause_and_return(ctx, s, d, age):
    """Robot A frozen (SIGSTOP) for FREEZE s with no other publisher, then
    thawed: the same publisher's states are taken again and control resumes
    ("When states come again (from the same publisher, ...)"). The summaries
    published on /diagnostics during the freeze have level ERROR (the safe
    state)."""
    b = bus.Bus(namespace=s["keys"]["namespace"])
    rd = b.reader(s["keys"]["diagnostics_topic"], msgs.DiagnosticArray, bus.RELIABLE_DEEP)
    r = d.ctl({"cmd": "setpoint", "point": [0.6, -0.4]})
    require(r.get("ok"), f"ctl setpoint refused: {r}")
    time.sleep(0.5)
    before = d.stats()
    rd.take(N=1000)
    os.kill(s["robot"].pid, signal.SIGSTOP)
    time.sleep(FREEZE)
    during = [a for a in rd.take(N=1000) if a.sample_info.valid_data]
    os.kill(s["robot"].pid, signal.SIGCONT)
    t_thaw = time.time_ns()
    time.sleep(0.6)
    after = d.stats()
    losses = after["link_losses"] - before["link_losses"]
    require(losses == 1, f"robot frozen for {FREEZE} s: link_losses +{losses}, not 1")
    din = after["ros2_messages_in"] - before["ros2_messages_in"]
    require(din > 300, f"the thawed robot's states: ros2_messages_in +{din} in 0.6 s")
    levels = [a.status[0].level for a in during if a.status]
    require(len(levels) >= 2, f"{len(levels)} diagnostics during a {FREEZE} s freeze")
    require(all(lv == 2 for lv in levels[1:]),
            f"diagnostic levels {levels} during the safe state, not ERROR (2)")
    note(ctx, f"robot frozen {FREEZE} s and thawed: link_losses +1, ros2_messages_in +{din} "
              f"in the 0.6 s after; diagnostic levels meanwhile {levels}")
    return t_thaw


def body(ctx):
    s = scenario.start(ctx)
    d, keys, cfg = s["daemon"], s["keys"], s["cfg"]
    age = cfg["safety"]["max_sample_age"]
    tick = cfg["control"].get("tick", 0.001)
    status_b = ctx.path("robot_b.json")
    rb = scenario.start_robot(ctx, keys, status_b, "--standby", "--stamp-mod", "7",
                              "--from-status", s["status"], name="robot_b")
    wait_for("robot B's writer matched by the daemon",
             lambda: (read_json(status_b) or {}).get("matched"), 15)
    frozen_back = pause_and_return(ctx, s, d, age)
    r = d.ctl({"cmd": "setpoint", "point": list(GOAL)})
    require(r.get("ok"), f"ctl setpoint refused: {r}")
    time.sleep(0.8)  # moving: the commands are not zero
    before = d.stats()
    t_kill = time.time_ns()
    os.kill(s["robot"].pid, signal.SIGKILL)
    os.kill(rb.pid, signal.SIGUSR1)
    s["robot"].wait()
    scenario.reach(ctx, status_b, GOAL, daemon=d, timeout=15)
    after = d.stats()
    rc = d.stop()
    require(rc == 0, f"rhcd exited {rc} at ctl stop")
    time.sleep(0.2)
    scenario.stop_observer(ctx, s["observer"], s["observer_out"])
    rows = [r for r in observer.load(s["observer_out"])]
    require(all(r["finite"] for r in rows), "a non-finite command was published")
    pre = [r for r in rows if r["t"] < t_kill]
    post = [r for r in rows if r["t"] >= t_kill]
    require(pre and any(r["u"] != [0.0, 0.0] for r in pre[-200:]),
            "the robot was not being driven before the kill (all commands zero)")
    zero = [r for r in post if r["u"] == [0.0, 0.0]]
    require(zero, "no zero command after the kill: the safe state never came")
    t_trip = (zero[0]["t"] - t_kill) / 1e9
    note(ctx, f"first zero command {t_trip * 1e3:.1f} ms after the kill "
              f"(max_sample_age {age * 1e3:.0f} ms)")
    require(t_trip <= age + TOL,
            f"first zero command {t_trip * 1e3:.1f} ms after kill -9, over "
            f"max_sample_age + {TOL * 1e3:.0f} ms = {(age + TOL) * 1e3:.0f} ms")
    from_b = [r for r in post if r["stamp"] is not None and r["stamp"] % 10 == 7]
    require(from_b, "no command ever answered robot B's states: B was never adopted")
    t_adopt = (from_b[0]["t"] - t_kill) / 1e9
    note(ctx, f"first command answering B {t_adopt * 1e3:.1f} ms after the kill "
              f"(2·max_sample_age = {2 * age * 1e3:.0f} ms)")
    require(t_adopt >= 2 * age - 0.005,
            f"B's states were used {t_adopt * 1e3:.1f} ms after the kill, before "
            f"2·max_sample_age = {2 * age * 1e3:.0f} ms of silence")
    moving_b = [r for r in from_b if r["u"] != [0.0, 0.0]]
    require(moving_b, "no non-zero command answering B: control never resumed")
    t_resume = (moving_b[0]["t"] - t_kill) / 1e9
    safe = [r for r in post if zero[0]["t"] <= r["t"] < moving_b[0]["t"]]
    bad = [r for r in safe if r["u"] != [0.0, 0.0]]
    require(not bad, f"{len(bad)} non-zero commands during the safe state, first {bad[0]['u']}"
            if bad else "")
    window = t_resume - t_trip
    require(len(safe) >= 0.5 * window / tick,
            f"{len(safe)} zero commands in {window * 1e3:.0f} ms of safe state: "
            f"not one every tick ({tick * 1e3:.0f} ms)")
    back = [r for r in rows if frozen_back < r["t"] < t_kill and r["u"] != [0.0, 0.0]
            and r["stamp"] is not None and r["stamp"] % 10 == 3]
    require(back, "no non-zero command answered robot A after it was thawed: not taken back")
    late_a = [r for r in post if r["t"] > zero[0]["t"] and r["stamp"] is not None
              and r["stamp"] % 10 == 3 and r["u"] != [0.0, 0.0]]
    require(not late_a, f"{len(late_a)} non-zero commands answering dead A after the trip")
    losses = after["link_losses"] - before["link_losses"]
    require(losses == 1, f"link_losses went up by {losses}, not 1, for one kill")
    note(ctx, f"resumed {t_resume * 1e3:.0f} ms after the kill; {len(safe)} zero commands "
              f"in the safe state; ros2_rejected +{after['ros2_rejected'] - before['ros2_rejected']}"
              f" (B's states before adoption)")
    took = [e for e in d.events() if "publisher" in str(e).lower()]
    require(took, "the takeover by a new publisher was not logged")
    return (f"trip {t_trip * 1e3:.1f} ms after kill -9 (age {age * 1e3:.0f} ms), zero commands "
            f"for {window * 1e3:.0f} ms, B adopted at {t_adopt * 1e3:.0f} ms, goal reached")


if __name__ == "__main__":
    main("kill_and_return", body)
