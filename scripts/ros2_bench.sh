#!/usr/bin/env bash
# The ROS 2 link's cost beside the UDP link's, in one script: the kinematic
# unicycle of config/ros2_kinematic.toml (Odometry in, TwistStamped out, the
# command stamped with the state it answers) run for SECONDS three times:
#   1. over ROS 2, the robot scripts/ros2/bench_robot.py on Cyclone DDS;
#   2. over the UDP plant link, the same Python robot (bench_robot.py --transport udp),
#      on the same config made external (scripts/ros2/udp_config.py);
#   3. over the UDP plant link, `rhcd plant` as the robot (scripts/link_bench.sh's way).
# Prints one table: the round trip as the robot measures it (now - the stamp
# of the state a command answers: p50, p99, p99.9), the daemon's own figures
# from its JSON log (ROS 2: ros2_round_trip_p50_us/p99_us; UDP: link_rtt_*),
# the fast loop's tick execution p99, and the closed-loop cost of the same
# robot on the same schedule over either link, with their ratio.
#
#   scripts/ros2_bench.sh SECONDS [--keep DIR]   (DIR receives the logs and the robots' JSON)
#   RHCD_ROS2_CONFIG  the scenario (default config/ros2_kinematic.toml)
#   RHCD_UDP_LISTEN   the UDP runs' link.listen (default 127.0.0.1:7600)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:?usage: scripts/ros2_bench.sh SECONDS [--keep DIR]}
keep=""
[ "${2:-}" = "--keep" ] && keep=${3:?--keep needs a directory}
venv="${RHCD_ROS2_VENV:-target/ros2-venv}"
config="${RHCD_ROS2_CONFIG:-config/ros2_kinematic.toml}"
# The robots import their shared modules: leave no __pycache__ in the tree.
export PYTHONDONTWRITEBYTECODE=1
export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$PWD/scripts/ros2/cyclonedds.xml}"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet -r scripts/ros2/requirements.txt
cargo build --profile dist -q
out=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$out"' EXIT
python3 scripts/ros2/udp_config.py "$config" "$out/udp.toml" --listen "${RHCD_UDP_LISTEN:-127.0.0.1:7600}"
robot_s=$(python3 -c "print($seconds + 2)")

# daemon NAME CONFIG ROBOT...: the daemon waits for the robot's first state,
# then controls for SECONDS; the robot outlives it by 2 s.
daemon() {
    local name=$1 cfg=$2
    shift 2
    timeout --signal=TERM "$((seconds + 30))" \
        ./target/dist/rhcd run --config "$cfg" --duration "$seconds" --log-format json 2> "$out/$name.log" &
    local pid=$!
    sleep 0.5
    "$@" 2> "$out/$name.robot.log" &
    local robot=$!
    wait "$pid" || { echo "ros2_bench.sh: $name: the daemon failed" >&2; tail -n 5 "$out/$name.log" >&2; exit 1; }
    wait "$robot" || true
}
daemon ros2 "$config" "$venv/bin/python" scripts/ros2/bench_robot.py --transport ros2 \
    --config "$config" --duration "$robot_s" --json "$out/ros2.json"
daemon udp "$out/udp.toml" "$venv/bin/python" scripts/ros2/bench_robot.py --transport udp \
    --config "$out/udp.toml" --duration "$robot_s" --json "$out/udp.json"
daemon plant "$out/udp.toml" ./target/dist/rhcd plant --config "$out/udp.toml" --duration "$robot_s"
"$venv/bin/python" scripts/ros2/bench_table.py "$out"
[ -n "$keep" ] && mkdir -p "$keep" && cp "$out"/*.log "$out"/*.json "$out"/*.toml "$keep"/
true
