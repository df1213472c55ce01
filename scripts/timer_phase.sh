#!/usr/bin/env bash
# The fast core's wake-up latency by phase within the tick: cyclictest, one
# process per phase, each waking at its own fixed offset from the whole
# seconds of CLOCK_MONOTONIC, on the fast loop's core, period and priority
# (read from CONFIG), all in the same window. Where the host disturbs the
# guest once a tick, the same program's tail depends on its phase; run
# WINDOWS windows back to back to see whether that phase moves.
#
#   scripts/timer_phase.sh SECONDS [WINDOWS] [PHASES] [CONFIG]
#   (defaults: 1 window, 8 phases per tick, config/paper.toml)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:?usage: scripts/timer_phase.sh SECONDS [WINDOWS] [PHASES] [CONFIG]}
windows=${2:-1}
phases=${3:-8}
config=${4:-config/paper.toml}
command -v cyclictest >/dev/null 2>&1 || { apt-get update -qq && apt-get install -y -qq rt-tests >/dev/null; }
read -r core priority period_us < <(python3 -c "import sys; sys.path.insert(0, 'scripts'); from rhcd_tables import fast_loop_placement as f; print(*f('$config'))")
out=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$out"' EXIT
for w in $(seq 1 "$windows"); do
  rm -f "$out"/*.txt
  for k in $(seq 0 $((phases - 1))); do
    offset=$((k * period_us / phases))
    cyclictest -m -q -p "$priority" -i "$period_us" -t 1 -a "$core" -h 20000 \
      --secaligned="$offset" -D "${seconds}s" > "$out/$offset.txt" 2>&1 &
  done
  wait
  echo "window $w of $windows, ${seconds} s, ended $(date +%T):"
  python3 scripts/rhcd_tables.py phases "$out"/*.txt
  echo
done
