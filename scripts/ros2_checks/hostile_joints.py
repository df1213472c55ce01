"""Malformed sensor_msgs/JointState for the cart-pole (config/ros2_cartpole.toml's
mapping, docs/ros2.md "Which messages count"), sent by the locked robot itself
in place of good states while it swings up and balances:

- refused and counted in `ros2_rejected`: a joint of `state_joints` missing or
  renamed, position or velocity arrays shorter than the names, NaN, inf or
  1e308 in a used field, a replayed stamp;
- accepted and counted in `ros2_messages_in`: an extra joint, the joints in
  another order (found by name);
- either: NaN in a field not used (an extra joint's position, the effort).

Control goes on: the pole is brought up and held (cos theta > 0.95 for 1.5 s),
then a goal_pose moves the cart (a goal with y != 0 is refused first, the
1-coordinate set point takes x only) and the pole stays up; every observed
command is finite and within the force bound, rhcd does not exit.
Counts allow for the best-effort reader of depth 1: the refused must be counted
at the share of the valid ones counted (less 15 %), never above what was sent.
"""

import time

import bus
import msgs
import observer
import scenario
from joint_robot import FMAX, KINDS
from common import Daemon, main, note, read_json, require, wait_for, write_config

EVERY, COUNT = 20, 10
CART_GOAL = 0.3  # m


def cart_goal(ctx, d, keys, status):
    """A goal for the 1-coordinate set point: y must be 0 (docs/ros2.md)."""
    b = bus.Bus(namespace=keys["namespace"])
    w = b.writer(keys["goal_topic"], msgs.PoseStamped, msgs.RELIABLE_LAST)
    require(bus.wait_matched(w, 10), "the daemon's goal reader did not match")
    before = d.stats()
    w.write(scenario.goal_msg(keys, 0.3, 0.2))
    time.sleep(0.3)
    after = d.stats()
    require(after["r_x"] == before["r_x"], f"a cart goal with y = 0.2 moved r_x to {after['r_x']}")
    dr = after["ros2_rejected"] - before["ros2_rejected"]
    require(dr >= 1, "a cart goal with y = 0.2 was not counted in ros2_rejected")
    w.write(scenario.goal_msg(keys, CART_GOAL, 0.0))
    wait_for(f"r_x = {CART_GOAL} from the goal", lambda: d.stats()["r_x"] == CART_GOAL, 2.0, 0.01)

    def there():
        s = read_json(status)
        return abs(s["state"][0] - CART_GOAL) <= 0.05 and s["up_for"] >= 1.0

    t0 = time.monotonic()
    wait_for(f"the cart within 0.05 m of p = {CART_GOAL}, pole up", there, 15, poll=0.1)
    note(ctx, f"cart goal y = 0.2 refused; p = {CART_GOAL} reached in "
              f"{time.monotonic() - t0:.1f} s with the pole up")


def body(ctx):
    over = {"safety": {"max_sample_age": scenario.MAX_SAMPLE_AGE},
            "report": {"summary_interval": 1.0}}
    path, cfg = write_config(ctx, "ros2_cartpole.toml", over)
    keys = scenario.ros2_keys(cfg)
    joints = cfg.get("ros2", {}).get("state_joints", ["cart", "pole"])
    require(joints == ["cart", "pole"], f"ros2.state_joints = {joints}: the robot names cart, pole")
    d = Daemon(ctx, path, cfg)
    obs = ctx.path("commands.jsonl")
    o = scenario.start_observer(ctx, keys, obs, kind="float64_multi_array")
    status = ctx.path("cartpole.json")
    ctx.spawn("joint_robot.py", "--status", status, "--state-topic", keys["state_topic"],
              "--command-topic", keys["command_topic"], "--inject", ",".join(KINDS),
              "--inject-every", EVERY, "--inject-count", COUNT, name="cartpole")
    d.wait_ready()
    n_bad = len(KINDS) * COUNT
    wait_for("the cart-pole's malformed states sent",
             lambda: sum((read_json(status) or {"bad": {}})["bad"].values()) >= n_bad,
             n_bad * EVERY * 0.001 * 3 + 30, poll=0.2)
    wait_for("the pole up for 1.5 s", lambda: (read_json(status) or {}).get("up_for", 0) >= 1.5
             and d.alive() is None, 20, poll=0.1)
    st = d.stats()
    time.sleep(0.12)  # the status file, written every 50 ms, then holds all counted
    rs = read_json(status)
    by = {v: sum(n for k, n in rs["bad"].items() if KINDS[k] == v)
          for v in ("refuse", "accept", "either")}
    rej, inn = st["ros2_rejected"], st["ros2_messages_in"]
    good = rs["sent"] + by["accept"]
    note(ctx, f"sent {rs['sent']} good, {by}; ros2_rejected {rej}, ros2_messages_in {inn}; "
              f"p = {rs['state'][0]:.3f} m, theta = {rs['state'][1]:.3f} rad")
    kept = inn / good
    require(0.5 * good <= inn <= good + by["either"],
            f"ros2_messages_in = {inn} for {good} valid JointStates "
            f"(+{by['either']} either way)")
    require(0.85 * kept * by["refuse"] <= rej <= by["refuse"] + by["either"],
            f"ros2_rejected = {rej} for {by['refuse']} JointStates to refuse "
            f"(+{by['either']} either way; {kept:.0%} of the valid ones counted)")
    cart_goal(ctx, d, keys, status)
    rc = d.stop()
    require(rc == 0, f"rhcd exited {rc} at ctl stop")
    time.sleep(0.2)
    scenario.stop_observer(ctx, o, obs)
    rows = observer.load(obs)
    require(len(rows) > 1000, f"only {len(rows)} commands observed")
    require(all(len(r["u"]) == 1 for r in rows), "a Float64MultiArray command without 1 value")
    bad = [r["u"] for r in rows if not r["finite"] or abs(r["u"][0]) > FMAX + 1e-9]
    require(not bad, f"{len(bad)} non-finite or out-of-bound commands, first {bad[0]}"
            if bad else "")
    rs = read_json(status)
    require(rs["nonfinite_cmds"] == 0 and rs["out_of_bounds"] == 0 and rs["wrong_size"] == 0,
            f"the robot refused commands: {rs}")
    return (f"{rej} malformed JointStates refused of {by['refuse']}, {inn} counted in, "
            f"pole up, {len(rows)} commands finite and bounded")


if __name__ == "__main__":
    main("hostile_joints", body)
