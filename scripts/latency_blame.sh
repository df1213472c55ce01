#!/usr/bin/env bash
# scripts/latency.sh with the scheduler traced on the fast core, then who held
# the core while the fast loop, cyclictest and the plant thread waited to run
# (scripts/latency_blame.py). Needs root and tracefs.
#
#   scripts/latency_blame.sh SECONDS [--quiet-core]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:?usage: scripts/latency_blame.sh SECONDS [--quiet-core]}
T=/sys/kernel/tracing
[ -e $T/trace ] || mount -t tracefs nodev $T
core=$(python3 -c "import sys; sys.path.insert(0, 'scripts'); from rhcd_tables import fast_loop_placement as f; print(f('config/paper.toml')[0])")
out=$(mktemp -d)
old_mask=$(cat $T/tracing_cpumask) old_kb=$(cat $T/buffer_size_kb)
events="sched/sched_waking sched/sched_switch"
restore() {
  echo 0 > $T/tracing_on
  for e in $events; do echo 0 > "$T/events/$e/enable"; done
  echo "$old_mask" > $T/tracing_cpumask
  echo "$old_kb" > $T/buffer_size_kb
  rm -rf "$out"
}
trap restore EXIT
echo 0 > $T/tracing_on
echo > $T/trace
printf '%x\n' $((1 << core)) > $T/tracing_cpumask
# About 9000 events a second on the core, 120 bytes each, with room.
echo $((seconds * 1500 + 4000)) > $T/buffer_size_kb
for e in $events; do echo 1 > "$T/events/$e/enable"; done
echo 1 > $T/tracing_on
scripts/latency.sh "$@"
echo 0 > $T/tracing_on
cat $T/trace > "$out/trace"
echo
python3 scripts/latency_blame.py "$out/trace" rhcd-fast cyclictest rhcd-plant
