#!/usr/bin/env bash
# The ROS 2 demo and check: rhcd's daemon, a ROS 2 participant of its own
# (docs/ros2.md), controls two robots written on Eclipse Cyclone DDS (the C
# core of ROS 2's rmw_cyclonedds) in other processes:
#   - the MuJoCo unicycle (scripts/ros2/mujoco_robot.py, config/ros2.toml):
#     nav_msgs/Odometry in, geometry_msgs/Wrench out; it must come within
#     0.25 m of every waypoint before the set point moves on;
#   - a cart-pole (scripts/ros2/cartpole_robot.py, config/ros2_cartpole.toml):
#     sensor_msgs/JointState in, std_msgs/Float64MultiArray out; it must swing
#     the pole up and hold it, |theta| <= 0.1 over the last 0.5 s;
# both with no safety trip. During the unicycle's run an operator's probe
# (scripts/ros2/probe.py) checks the /diagnostics statuses against the page;
# last, a goal sent as RViz's "2D Goal Pose" does must become the set point of
# a kinematic unicycle (config/ros2_kinematic.toml, scripts/ros2/bench_robot.py),
# and a goal in `map`, RViz's usual fixed frame, must be taken through the
# robot's map -> odom transform on /tf_static and reached in odom.
# Exits 1 when any fails.
#
#   scripts/ros2.sh [SECONDS]       (the unicycle's run, default 20; the cart-pole's is 5)
#
# Makes a venv with the pinned Cyclone DDS and MuJoCo (scripts/ros2/
# requirements.txt) on first use and builds rhcd. Discovery runs over the
# loopback by unicast (scripts/ros2/cyclonedds.xml), as CI hosts often have
# no multicast there.
#   RHCD_ROS2_VENV   the venv (default target/ros2-venv)
#   RHCD_ROS2_OUT    the outputs (default target/ros2)
#   RHCD_ROS2_CONFIGS  where ros2.toml, ros2_cartpole.toml, ros2_kinematic.toml are (default config)
set -euo pipefail
cd "$(dirname "$0")/.."
run_s="${1:-20}"
cartpole_s="${RHCD_ROS2_CARTPOLE_SECONDS:-5}"
venv="${RHCD_ROS2_VENV:-target/ros2-venv}"
out="${RHCD_ROS2_OUT:-target/ros2}"
configs="${RHCD_ROS2_CONFIGS:-config}"
# The robots import their shared modules: leave no __pycache__ in the tree.
export PYTHONDONTWRITEBYTECODE=1
export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$PWD/scripts/ros2/cyclonedds.xml}"

if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet -r scripts/ros2/requirements.txt
cargo build --release --quiet

# run NAME CONFIG SECONDS ROBOT [ARGS...]: the daemon waits for the robot's first state,
# then controls for SECONDS; the robot outlives it by 2 s (its watchdog then
# zeroes its actuators). A daemon that never hears the robot is ended.
run() {
    local name=$1 config=$2 seconds=$3 robot=$4 dir="$out/$1"
    shift 4
    mkdir -p "$dir"
    timeout --signal=TERM "$((seconds + 30))" \
        target/release/rhcd run --config "$config" --duration "$seconds" \
        --record "$dir/daemon.csv" --log-format json 2> "$dir/daemon.log" &
    local daemon=$!
    sleep 0.5
    "$venv/bin/python" "$robot" "$@" --config "$config" \
        --duration "$(python3 -c "print($seconds + 2)")" --record "$dir/robot.csv" 2> "$dir/robot.log" &
    local plant=$!
    local status=0
    wait "$daemon" || status=$?
    wait "$plant" || true
    cat "$dir/robot.log" >&2
    if [ "$status" -ne 0 ]; then
        echo "ros2.sh: $name: the daemon exited with $status (log: $dir/daemon.log)" >&2
        tail -n 5 "$dir/daemon.log" >&2
        return 1
    fi
}

failed=0
echo "== unicycle over ROS 2 (config/ros2.toml, MuJoCo, Odometry in, Wrench out)"
mkdir -p "$out/unicycle"
"$venv/bin/python" scripts/ros2/probe.py --config "$configs/ros2.toml" diagnostics \
    --duration "$(python3 -c "print($run_s + 2)")" --json "$out/unicycle/diagnostics.json" \
    2> "$out/unicycle/diagnostics.log" &
probe=$!
if run unicycle "$configs/ros2.toml" "$run_s" scripts/ros2/mujoco_robot.py; then
    "$venv/bin/python" scripts/mujoco/check_path.py --config "$configs/ros2.toml" \
        --trace "$out/unicycle/daemon.csv" --log "$out/unicycle/daemon.log" \
        --figure "$out/unicycle/path.svg" || failed=1
else
    failed=1
fi
wait "$probe" || failed=1
cat "$out/unicycle/diagnostics.log"
echo "== cart-pole over ROS 2 (config/ros2_cartpole.toml, JointState in, Float64MultiArray out)"
if run cartpole "$configs/ros2_cartpole.toml" "$cartpole_s" scripts/ros2/cartpole_robot.py; then
    "$venv/bin/python" scripts/ros2/check_cartpole.py \
        --trace "$out/cartpole/daemon.csv" --log "$out/cartpole/daemon.log" || failed=1
else
    failed=1
fi
echo "== a goal over ROS 2 (config/ros2_kinematic.toml, PoseStamped on the goal topic)"
goal_x=0.5 goal_y=-0.5
"$venv/bin/python" scripts/ros2/probe.py --config "$configs/ros2_kinematic.toml" goal "$goal_x" "$goal_y" \
    --delay 2 &
probe=$!
mkdir -p "$out/goal"
if run goal "$configs/ros2_kinematic.toml" 4 scripts/ros2/bench_robot.py --transport ros2; then
    python3 - "$out/goal/daemon.log" "$goal_x" "$goal_y" <<'PY' || failed=1
import json, sys
final = [json.loads(l) for l in open(sys.argv[1]) if '"kind":"final"' in l][-1]
want = (float(sys.argv[2]), float(sys.argv[3]))
got = (final["r_x"], final["r_y"])
print(f"set point at the end ({got[0]:g}, {got[1]:g}), the goal ({want[0]:g}, {want[1]:g}); "
      f"ros2_rejected={final.get('ros2_rejected')} safety_trips={final['safety_trips']} "
      f"last_trip_cause={final['last_trip_cause']} stale_samples={final['stale_samples']}")
# A Python robot at 1 kHz on a loaded machine can fall silent for longer than
# safety.max_sample_age: the daemon then trips on the stale sample and
# recovers, which is the robot's lateness, not the goal's. Any other trip, or
# one that did not end, fails the step.
robot_late = final["last_trip_cause"] == "stale_sample" and not final["verdict"].startswith("failed")
if max(abs(a - b) for a, b in zip(got, want)) > 1e-9:
    sys.exit("ros2.sh: the goal did not become the set point")
if final["safety_trips"] != 0 and not robot_late:
    sys.exit("ros2.sh: a safety trip other than the robot's stale samples")
PY
else
    failed=1
fi
wait "$probe" || failed=1
echo "== a goal in map over ROS 2 (map -> odom on /tf_static, the goal taken into odom)"
# The robot publishes map -> odom as a localizer does: odom's origin at (1, 0.5)
# in map, turned by 0.3 rad. The goal (1.5, 0.2) in map is then, by hand,
# R(-0.3)((1.5, 0.2) - (1, 0.5)) in odom:
#   (0.5 cos 0.3 - 0.3 sin 0.3, -0.5 sin 0.3 - 0.3 cos 0.3) = (0.389012, -0.434361).
# Sent 3 s in (three times, 0.2 s apart), once the transform has had time to come.
"$venv/bin/python" scripts/ros2/probe.py --config "$configs/ros2_kinematic.toml" goal 1.5 0.2 \
    --frame map --delay 3 &
probe=$!
mkdir -p "$out/goal_in_map"
if run goal_in_map "$configs/ros2_kinematic.toml" 10 scripts/ros2/bench_robot.py --transport ros2 \
    --tf-static map odom 1 0.5 0.3 --json "$out/goal_in_map/robot.json"; then
    python3 - "$out/goal_in_map/daemon.log" "$out/goal_in_map/robot.json" <<'PY' || failed=1
import json, math, sys
final = [json.loads(l) for l in open(sys.argv[1]) if '"kind":"final"' in l][-1]
robot = json.load(open(sys.argv[2]))
c, s = math.cos(0.3), math.sin(0.3)
want = (0.5 * c - 0.3 * s, -0.5 * s - 0.3 * c)  # the goal in odom, by hand (above)
got = (final["r_x"], final["r_y"])
x, y, th = robot["final_state"]
la = 0.25  # kinematic_unicycle's default la (`rhcd models`): the regulated point
point = (x + la * math.cos(th), y + la * math.sin(th))
miss = math.hypot(point[0] - want[0], point[1] - want[1])
print(f"goal (1.5, 0.2) in map: set point at the end ({got[0]:.6f}, {got[1]:.6f}) in odom, "
      f"by hand ({want[0]:.6f}, {want[1]:.6f}); the robot's point ended at "
      f"({point[0]:.4f}, {point[1]:.4f}), {miss:.4f} m from it; "
      f"ros2_rejected={final.get('ros2_rejected')} safety_trips={final['safety_trips']}")
if max(abs(a - b) for a, b in zip(got, want)) > 1e-9:
    sys.exit("ros2.sh: the goal in map did not become its point in odom as the set point")
if miss > 0.05:
    sys.exit(f"ros2.sh: the robot ended {miss:.3f} m from the goal in odom, over 0.05 m")
PY
else
    failed=1
fi
wait "$probe" || failed=1
exit "$failed"
