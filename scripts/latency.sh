#!/usr/bin/env bash
# The fast loop's wake-up latency against cyclictest at the same period,
# priority and core (read from the config), side by side in one run.
#
#   scripts/latency.sh SECONDS [--keep DIR] [--quiet-core]
#
# --keep DIR: DIR receives both raw outputs. --quiet-core (root): the kernel
# threads that may run on any core are kept off the fast core for the run
# (scripts/quiet_core.py says why), then given back their cores.
set -euo pipefail
cd "$(dirname "$0")/.."
usage="usage: scripts/latency.sh SECONDS [--keep DIR] [--quiet-core]"
seconds=${1:?$usage}
shift
keep="" quiet=""
while [ $# -gt 0 ]; do
  case $1 in
    --keep) keep=${2:?--keep needs a directory}; shift ;;
    --quiet-core) quiet=1 ;;
    *) echo "$usage" >&2; exit 2 ;;
  esac
  shift
done

command -v cyclictest >/dev/null 2>&1 || { apt-get update -qq && apt-get install -y -qq rt-tests >/dev/null; }
cargo build --release -q
out=$(mktemp -d)
config=config/paper.toml
trap 'kill $(jobs -p) 2>/dev/null || true; [ -f "$out/moved" ] && python3 scripts/quiet_core.py restore "$out/moved"; rm -rf "$out"' EXIT
if [ -n "$quiet" ]; then
  python3 scripts/quiet_core.py move "$config" > "$out/moved"
  echo "kept off the fast core: $(awk '{print $2}' "$out/moved" | tr '\n' ' ')"
fi
# shellcheck disable=SC2046 # the arguments are words
cyclictest $(python3 scripts/rhcd_tables.py cyclictest-args "$config" "$seconds") > "$out/cyclictest.txt" 2>&1 &
ct=$!
./target/release/rhcd run --config "$config" --duration "$seconds" --log-format json 2> "$out/rhcd.log"
wait $ct || true
python3 scripts/rhcd_tables.py latency "$out/cyclictest.txt" "$out/rhcd.log"
[ -n "$keep" ] && cp "$out/cyclictest.txt" "$out/rhcd.log" "$keep"/
true
