"""Hostile twists for a model that uses them: config/ros2.toml's unicycle
(states x, y, theta, v, omega from Odometry; Wrench commands), the Python
robot in its dynamic mode (F and tau accelerate it, with [plant.robot]'s mass
and inertia). The locked robot itself sends, in place of good states, NaN and
1e308 in twist.twist (used here: v and omega), and NaN, 1e308 and a zero
quaternion in the pose. docs/ros2.md: each refused and counted in
`ros2_rejected`; every command observed finite; the robot reaches its set
point; rhcd does not exit. The count is judged as in hostile.py: at the share
of the valid states the depth-1 reader counted (less 15 %), never above what
was sent.
"""

import time

import observer
import scenario
from common import Daemon, main, note, read_json, require, unicycle_point, wait_for, write_config

KINDS = ["nan_twist", "big_twist", "nan_x", "big_y", "zero_quat"]
EVERY, COUNT = 25, 10
START = (0.0, 0.0, 0.0)
GOAL = (0.9, 0.4)


def body(ctx):
    over = {"safety": {"max_sample_age": scenario.MAX_SAMPLE_AGE},
            "report": {"summary_interval": 1.0},
            "reference": {"waypoints": [list(GOAL)], "dwell": 1000.0}}
    path, cfg = write_config(ctx, "ros2.toml", over, drop=("reference",))
    keys = scenario.ros2_keys(cfg)
    robot = cfg.get("plant", {}).get("robot", {})
    mass, inertia = robot.get("mass", 4.0), robot.get("inertia", 0.08)
    la = robot.get("la", scenario.LA)
    d = Daemon(ctx, path, cfg)
    obs = ctx.path("commands.jsonl")
    o = scenario.start_observer(ctx, keys, obs, kind="wrench")
    status = ctx.path("robot.json")
    scenario.start_robot(ctx, keys, status, "--state", ",".join(map(str, START)),
                         "--command-type", "wrench", "--mass", mass, "--inertia", inertia,
                         "--umax", "1e6,1e6", "--inject", ",".join(KINDS),
                         "--inject-after", "1.0", "--inject-every", EVERY,
                         "--inject-count", COUNT)
    d.wait_ready()
    n_bad = len(KINDS) * COUNT
    wait_for("the robot's bad states sent",
             lambda: sum((read_json(status) or {"bad": {}})["bad"].values()) >= n_bad,
             n_bad * EVERY * 0.001 * 3 + 30, poll=0.2)
    st = d.stats()
    time.sleep(0.12)  # the status file, written every 50 ms, then holds all counted
    rs = read_json(status)
    rej, inn = st["ros2_rejected"], st["ros2_messages_in"]
    kept = inn / rs["sent"]
    note(ctx, f"{rs['bad']} sent; ros2_rejected {rej}, ros2_messages_in {inn} of "
              f"{rs['sent']} good ({kept:.0%})")
    require(0.5 * rs["sent"] <= inn <= rs["sent"],
            f"ros2_messages_in = {inn} for {rs['sent']} good states")
    require(0.85 * kept * n_bad <= rej <= n_bad,
            f"ros2_rejected = {rej} for {n_bad} bad states, the twist ones among them "
            f"({kept:.0%} of the good ones counted)")

    def there():
        d.alive()
        s = read_json(status)
        p = unicycle_point((s["x"], s["y"], s["th"]), la)
        return abs(p[0] - GOAL[0]) <= 0.1 and abs(p[1] - GOAL[1]) <= 0.1

    t0 = time.monotonic()
    wait_for(f"the unicycle's point within 0.1 m of {GOAL}", there, 30, poll=0.1)
    note(ctx, f"reached {GOAL} within 0.1 m, {time.monotonic() - t0:.1f} s after the attack")
    rc = d.stop()
    require(rc == 0, f"rhcd exited {rc} at ctl stop")
    time.sleep(0.2)
    scenario.stop_observer(ctx, o, obs)
    rows = observer.load(obs)
    require(len(rows) > 1000, f"only {len(rows)} commands observed")
    bad = [r["u"] for r in rows if not r["finite"]]
    require(not bad, f"{len(bad)} non-finite Wrench commands, first {bad[0]}" if bad else "")
    require(all(r["rest_zero"] for r in rows), "a Wrench field other than force.x, torque.z not 0")
    require(read_json(status)["nonfinite_cmds"] == 0, "the robot received non-finite commands")
    return f"{rej} of {n_bad} bad states refused (twist NaN/1e308 among them), goal reached"


if __name__ == "__main__":
    main("hostile_twist", body)
