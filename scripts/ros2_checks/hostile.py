"""Hostile states on the Odometry topic (docs/ros2.md, "Which messages count").

Phases, the robot driven to a new set point in each (control must go on):
1. The locked robot itself sends bad states in place of good ones: NaN, inf
   and 1e308 in the pose, NaN and 1e308 in the twist (unused by this model),
   quaternions of norm 0 and 1e-9, wrong frames, a replayed stamp and a stamp
   of 0. Each refused one is counted in `ros2_rejected`, every good state in
   `ros2_messages_in`.
2. A second publisher (another process, valid states of another pose, 500 Hz):
   its states refused and counted (at least half: they share the reader's one
   slot with the robot's, see below), none answered by a command.
3. A publisher given up is never taken back: robot A is frozen (SIGSTOP), B
   takes over after the silence, A thawed (SIGCONT) is refused.
4. Last, a flood from another process for 5 s, aimed at 100 000 states a
   second (the rate reached is measured and reported): refused and counted,
   the robot (B) still the one controlled, and it reaches its set point.
Throughout: every command observed is finite and inside the input bounds, the
robot never saw one that was not, and rhcd does not exit.

Counts are compared with what was sent, allowing for the best-effort state
reader of depth 1 (the sensor-data profile), which may lose a state when two
arrive between the daemon's takes: the share of the good states counted is
measured, and the bad ones must be counted at that share (less 15 %), never
more than were sent.
"""

import os
import signal
import time

import observer
import scenario
from common import CheckFailed, main, note, read_json, require, wait_for
from unicycle_robot import KINDS

GOALS = [(1.0, 0.5), (0.2, 1.0), (-0.6, 0.2), (0.3, -0.6)]
EVERY, COUNT = 25, 10
FLOOD = 100_000  # states a second, aimed at


def setpoint(d, goal):
    r = d.ctl({"cmd": "setpoint", "point": list(goal)})
    require(r.get("ok"), f"ctl setpoint {goal} refused: {r}")


def within(n, lo, hi, what):
    require(lo <= n <= hi, f"{what}: {n}, expected between {lo:.0f} and {hi:.0f}")


def phase_inside(ctx, s, d):
    """Bad states from the locked publisher itself."""
    status = s["status"]
    setpoint(d, GOALS[0])
    n_kinds = len(KINDS)
    wait_for("the robot's bad states sent",
             lambda: sum(read_json(status)["bad"].values()) >= n_kinds * COUNT,
             n_kinds * COUNT * EVERY * 0.001 * 3 + 20, poll=0.2)
    time.sleep(0.2)
    st = d.stats()
    time.sleep(0.12)  # the status file, written every 50 ms, then holds all counted
    rs = read_json(status)
    must = sum(n for k, n in rs["bad"].items() if KINDS[k])
    maybe = sum(n for k, n in rs["bad"].items() if not KINDS[k])
    rej, inn = st["ros2_rejected"], st["ros2_messages_in"]
    note(ctx, f"inside: {must} bad states that must be refused, {maybe} with a bad unused "
              f"twist; ros2_rejected {rej}, ros2_messages_in {inn} of {rs['sent']} good sent")
    kept = inn / rs["sent"]
    within(inn, 0.5 * rs["sent"], rs["sent"] + maybe, "ros2_messages_in for its good states")
    within(rej, 0.85 * kept * must, must + maybe,
           f"ros2_rejected after the locked robot's bad states ({kept:.0%} of its good ones in)")
    scenario.reach(ctx, status, GOALS[0], daemon=d)
    return rej


def phase_intruder(ctx, s, d, rate, duration, goal, label, mod):
    """Another process publishing; returns (its result, ros2_rejected's rise, the
    share of the robot's own states counted meanwhile, what it broke)."""
    before, sent0 = d.stats(), read_json(s["status"])["sent"]
    out = ctx.path(f"{label}.json")
    start = ctx.path(f"{label}.go")
    p = ctx.spawn("intruder.py", "--topic", s["keys"]["state_topic"], "--rate", rate,
                  "--duration", duration, "--out", out, "--start-file", start,
                  "--stamp-mod", mod, name=label)
    time.sleep(2.0)  # discovery of the intruder's writer
    setpoint(d, goal)
    open(start, "w").close()
    p.wait(duration + 30)
    res = read_json(out)
    require(res and res["matched"], f"the {label}'s writer was never matched by the daemon")
    after, sent1 = d.stats(), read_json(s["status"])["sent"]
    dr = after["ros2_rejected"] - before["ros2_rejected"]
    din = after["ros2_messages_in"] - before["ros2_messages_in"]
    kept = din / max(1, sent1 - sent0)
    note(ctx, f"{label}: {res['sent']} states in {res['seconds']:.2f} s = {res['rate']:.0f}/s; "
              f"ros2_rejected +{dr}; meanwhile {din} of the robot's {sent1 - sent0} states "
              f"counted ({kept:.0%}); link_losses +{after['link_losses'] - before['link_losses']}")
    problems = []
    if dr > res["sent"]:
        problems.append(f"{label}: ros2_rejected +{dr} for {res['sent']} states sent")
    if din > sent1 - sent0 + 100:  # the robot's status file lags by up to 50 states
        problems.append(f"{label}: ros2_messages_in +{din} while the robot sent "
                        f"{sent1 - sent0}: the {label}'s publisher was adopted (link_losses "
                        f"+{after['link_losses'] - before['link_losses']}) and the robot "
                        f"refused from then on")
    return res, dr, kept, problems


def phase_zombie(ctx, s, d):
    """A frozen then thawed publisher, after B took its place, stays refused."""
    keys, age = s["keys"], s["cfg"]["safety"]["max_sample_age"]
    status_b = ctx.path("robot_b.json")
    rb = scenario.start_robot(ctx, keys, status_b, "--standby", "--stamp-mod", "7",
                              "--from-status", s["status"], name="robot_b")
    wait_for("robot B matched", lambda: (read_json(status_b) or {}).get("matched"), 15)
    os.kill(s["robot"].pid, signal.SIGSTOP)
    os.kill(rb.pid, signal.SIGUSR1)
    time.sleep(max(0.5, 6 * age))
    before = d.stats()
    t_thaw = time.time_ns()
    os.kill(s["robot"].pid, signal.SIGCONT)
    setpoint(d, GOALS[3])
    time.sleep(1.0)
    after = d.stats()
    s["robot"].terminate()
    s["robot"].wait(10)
    dr = after["ros2_rejected"] - before["ros2_rejected"]
    note(ctx, f"zombie: A thawed after {max(0.5, 6 * age):.2f} s, ros2_rejected +{dr} in 1 s")
    require(dr >= 500, f"the thawed publisher's states: ros2_rejected +{dr} in 1 s, not ~1000")
    scenario.reach(ctx, status_b, GOALS[3], daemon=d)
    return t_thaw, status_b


def phase_flood(ctx, s, d, goal):
    """The flood, last: what it broke is returned, for after the other verdicts."""
    fl, dr_f, _, broken = phase_intruder(ctx, s, d, FLOOD, 5.0, goal, "flood", "9")
    if dr_f == 0:
        broken.append("flood: not one of its states counted in ros2_rejected")
    try:
        scenario.reach(ctx, s["status"], goal, daemon=d, timeout=10)
    except CheckFailed as e:
        broken.append(f"after the flood {e}")
    return fl, dr_f, broken


def body(ctx):
    robot_args = ("--inject", ",".join(KINDS), "--inject-after", "1.0",
                  "--inject-every", EVERY, "--inject-count", COUNT)
    s = scenario.start(ctx, robot_args=robot_args)
    d = s["daemon"]
    rej = phase_inside(ctx, s, d)
    intr, dr_i, kept, problems = phase_intruder(ctx, s, d, 500, 2.0, GOALS[1], "intruder", "5")
    require(not problems, "; ".join(problems))
    require(dr_i >= 0.5 * intr["sent"],
            f"second publisher: {dr_i} of its {intr['sent']} states counted in ros2_rejected "
            f"({kept:.0%} of the robot's counted meanwhile)")
    scenario.reach(ctx, s["status"], GOALS[1], daemon=d)
    status_a = s["status"]
    t_thaw, s["status"] = phase_zombie(ctx, s, d)
    fl, dr_f, broken = phase_flood(ctx, s, d, GOALS[2])
    d.alive()
    rc = d.stop()
    require(rc == 0, f"rhcd exited {rc} at ctl stop after the attacks")
    time.sleep(0.2)
    scenario.stop_observer(ctx, s["observer"], s["observer_out"])
    rows = observer.load(s["observer_out"])
    require(len(rows) > 1000, f"only {len(rows)} commands observed")
    nonfinite = [r for r in rows if not r["finite"]]
    require(not nonfinite, f"{len(nonfinite)} non-finite commands published, first {nonfinite[0]['u']}"
            if nonfinite else "")
    vmax, wmax = s["cfg"]["control"]["input_max"]
    over = [r for r in rows if abs(r["u"][0]) > vmax + 1e-9 or abs(r["u"][1]) > wmax + 1e-9]
    require(not over, f"{len(over)} commands outside the input bounds, first {over[0]['u']}"
            if over else "")
    for st_path in (status_a, s["status"]):
        rs = read_json(st_path)
        require(rs["nonfinite_cmds"] == 0 and rs["out_of_bounds"] == 0,
                f"a robot received {rs['nonfinite_cmds']} non-finite and "
                f"{rs['out_of_bounds']} out-of-bounds commands")
    require(not broken, "; ".join(broken))
    for mod, who in ((5, "the second publisher"), (9, "the flood")):
        n = sum(1 for r in rows if r["stamp"] is not None and r["stamp"] % 10 == mod)
        require(not n, f"{n} commands answered {who}'s states: it took the robot's place")
    zombie = [r for r in rows if r["t"] > t_thaw and r["stamp"] is not None
              and r["stamp"] % 10 == 3]
    require(not zombie, f"{len(zombie)} commands answered the thawed publisher given up before")
    return (f"{rej} bad states of the locked robot refused, second publisher "
            f"{dr_i}/{intr['sent']} refused, flood {fl['rate']:.0f}/s ({dr_f} counted), "
            f"zombie refused, {len(rows)} commands all finite and bounded")


if __name__ == "__main__":
    main("hostile", body)
