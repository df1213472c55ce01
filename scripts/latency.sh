#!/usr/bin/env bash
# The fast loop's wake-up latency against cyclictest at the same period
# (1 ms), priority (80) and core (1), side by side in one run.
#
#   scripts/latency.sh SECONDS [--keep DIR]   (DIR receives both raw outputs)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:?usage: scripts/latency.sh SECONDS [--keep DIR]}
keep=""
[ "${2:-}" = "--keep" ] && keep=${3:?--keep needs a directory}

command -v cyclictest >/dev/null 2>&1 || { apt-get update -qq && apt-get install -y -qq rt-tests >/dev/null; }
cargo build --release -q
out=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$out"' EXIT

cyclictest -m -q -p 80 -i 1000 -t 1 -a 1 -h 20000 -D "${seconds}s" > "$out/cyclictest.txt" 2>&1 &
ct=$!
./target/release/rhcd run --config config/paper.toml --duration "$seconds" --log-format json 2> "$out/rhcd.log"
wait $ct || true
python3 scripts/latency_table.py "$out/cyclictest.txt" "$out/rhcd.log"
[ -n "$keep" ] && cp "$out/cyclictest.txt" "$out/rhcd.log" "$keep"/
true
