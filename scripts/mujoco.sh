#!/usr/bin/env bash
# The MuJoCo demo and check: rhcd's daemon (config/external.toml) controls a
# unicycle robot simulated by MuJoCo in another process, over the UDP link.
#
#   scripts/mujoco.sh [SECONDS]      (default 20)
#
# Makes a venv with the pinned MuJoCo (scripts/mujoco/requirements.txt) on
# first use, builds rhcd, runs both sides for SECONDS of control, then writes
# the daemon's trace, the robot's, a figure of the path against the waypoints,
# and a table of how close the robot came to each; exits 1 unless it came
# within 0.25 m of every waypoint before the set point moved on, with no
# safety trip.
#   RHCD_MUJOCO_VENV  the venv (default target/mujoco-venv)
#   RHCD_MUJOCO_OUT   the outputs (default target/mujoco)
set -euo pipefail
cd "$(dirname "$0")/.."
run_s="${1:-20}"
venv="${RHCD_MUJOCO_VENV:-target/mujoco-venv}"
out="${RHCD_MUJOCO_OUT:-target/mujoco}"
# The robots import their shared modules: leave no __pycache__ in the tree.
export PYTHONDONTWRITEBYTECODE=1
config=config/external.toml
mkdir -p "$out"

if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet -r scripts/mujoco/requirements.txt
cargo build --release --quiet

# The daemon waits for the robot's first state, then controls for run_s.
target/release/rhcd run --config "$config" --duration "$run_s" \
    --record "$out/daemon.csv" --log-format json 2> "$out/daemon.log" &
daemon=$!
trap 'kill "$daemon" 2>/dev/null || true' EXIT
sleep 0.5
"$venv/bin/python" scripts/mujoco/mujoco_plant.py --config "$config" \
    --duration "$(python3 -c "print($run_s + 2)")" --record "$out/robot.csv" &
robot=$!
wait "$daemon"
trap - EXIT
wait "$robot"
"$venv/bin/python" scripts/mujoco/check_path.py --config "$config" \
    --trace "$out/daemon.csv" --log "$out/daemon.log" --figure "$out/path.svg"
