#!/usr/bin/env bash
# All benchmarks in one run: the criterion benches (ours and the Clarabel peer
# on the same problem, same machine, same process), then 30 s of the daemon
# beside cyclictest, then the link against the in-process plant (30 s each),
# then the nonlinear planner against IPOPT and fatrop (scripts/peer_nmpc.sh,
# same machine, same run), then the cart-pole swing-up against acados SQP and
# RTI (scripts/peer_cartpole.sh, same run), then its cold solves against
# Crocoddyl's BoxFDDP (scripts/peer_ddp.sh, C++); prints markdown tables. Each
# bench is criterion's median with the fastest and slowest of its samples (the
# repeats' min–max); rhcd is built as installed (`cargo bench`'s and `--profile
# dist`'s one codegen unit and thin LTO). Read ratios and medians: the absolute
# figures belong to this machine and this moment.
#
#   scripts/bench.sh [LATENCY_SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

cargo bench --bench controller -- --warm-up-time 2 --measurement-time 5 --noplot > "$out/criterion.txt" 2>&1 \
  || { cat "$out/criterion.txt"; exit 1; }
scripts/latency.sh "$seconds" --keep "$out" > "$out/latency.txt"
scripts/link_bench.sh "$seconds" > "$out/link.txt"
scripts/peer_nmpc.sh "$out/peer_nmpc.json"
scripts/peer_cartpole.sh "$out/peer_cartpole.json" > /dev/null
scripts/peer_ddp.sh "$out/peer_ddp.json"

python3 scripts/rhcd_tables.py bench "$out"
