#!/usr/bin/env bash
# The link's cost: config/external.toml run twice in one script, once with
# the robot in process (its [plant.robot] as the plant thread) and once over
# the UDP link with `rhcd plant` as the robot; prints the round trip and the
# fast loop's tick execution side by side.
#
#   scripts/link_bench.sh SECONDS [--keep DIR]   (DIR receives both logs)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:?usage: scripts/link_bench.sh SECONDS [--keep DIR]}
keep=""
[ "${2:-}" = "--keep" ] && keep=${3:?--keep needs a directory}
cargo build --profile dist -q
out=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$out"' EXIT

# The same scenario with the robot as the in-process plant.
python3 - config/external.toml "$out/inproc.toml" <<'PY'
import sys
text = open(sys.argv[1]).read()
external = '[plant]\nkind = "external"\n\n[plant.robot]'
assert external in text, "config/external.toml changed its [plant] table"
open(sys.argv[2], "w").write(text.replace(external, "[plant]"))
PY
./target/dist/rhcd run --config "$out/inproc.toml" --duration "$seconds" --log-format json 2> "$out/inproc.log"
./target/dist/rhcd run --config config/external.toml --duration "$seconds" --log-format json 2> "$out/link.log" &
daemon=$!
sleep 0.3
./target/dist/rhcd plant --config config/external.toml --duration "$((seconds + 2))" 2> "$out/robot.log" &
wait $daemon
wait
python3 scripts/rhcd_tables.py link "$out/inproc.log" "$out/link.log"
[ -n "$keep" ] && cp "$out/inproc.log" "$out/link.log" "$keep"/
true
