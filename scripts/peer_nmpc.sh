#!/usr/bin/env bash
# Runs the peer solvers (IPOPT and fatrop through CasADi, pinned in
# scripts/peer_nmpc.requirements.txt) on the stored cases, in a venv made on
# first use; writes their costs, u*_0 and times as JSON.
#
#   scripts/peer_nmpc.sh OUT.json [SET]
#     SET: paper (default), random, cartpole, rail, corridor, obstacle, quadrotor, car
#     tests/data/peer_nmpc.json, peer_nmpc_random.json, peer_nmpc_cartpole.json,
#     peer_nmpc_rail.json, peer_nmpc_corridor.json, peer_nmpc_obstacle.json,
#     peer_nmpc_quadrotor.json and peer_nmpc_car.json were made so
#   RHCD_PEER_VENV  the venv (default target/peer-venv)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: scripts/peer_nmpc.sh OUT.json [paper|random|cartpole|rail|corridor|obstacle|quadrotor|car]}
set=${2:-paper}
venv="${RHCD_PEER_VENV:-target/peer-venv}"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet -r scripts/peer_nmpc.requirements.txt
# CasADi's solvers print to stdout; the JSON is the result.
"$venv/bin/python" scripts/peer_nmpc.py "$out" --times --set "$set" > /dev/null
