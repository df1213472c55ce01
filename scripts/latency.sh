#!/usr/bin/env bash
# The fast loop's wake-up latency against cyclictest at the same period,
# priority and core (read from the config), side by side in one run.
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

config=config/paper.toml
# shellcheck disable=SC2046 # the arguments are words
cyclictest $(python3 scripts/rhcd_tables.py cyclictest-args "$config" "$seconds") > "$out/cyclictest.txt" 2>&1 &
ct=$!
./target/release/rhcd run --config "$config" --duration "$seconds" --log-format json 2> "$out/rhcd.log"
wait $ct || true
python3 scripts/rhcd_tables.py latency "$out/cyclictest.txt" "$out/rhcd.log"
[ -n "$keep" ] && cp "$out/cyclictest.txt" "$out/rhcd.log" "$keep"/
true
