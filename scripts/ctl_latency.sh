#!/usr/bin/env bash
# Command latency from the control socket to the fast loop following the new set
# point: the daemon on config/soak.toml for SECONDS with a record, and
# scripts/ctl_latency.py sending set points at random moments; prints one JSON line.
#
#   scripts/ctl_latency.sh SECONDS
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:?usage: scripts/ctl_latency.sh SECONDS}
cargo build --profile dist -q
out=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$out"' EXIT
# Its own socket (soak.toml's is rhcd.sock, in the working directory).
sed "s|^control_socket = .*|control_socket = \"$out/ctl.sock\"|" config/soak.toml > "$out/soak.toml"
grep -q "^control_socket = \"$out/ctl.sock\"" "$out/soak.toml"
./target/dist/rhcd run --config "$out/soak.toml" --duration "$seconds" \
  --record "$out/rec.csv" 2> "$out/rhcd.log" &
python3 scripts/ctl_latency.py "$out/ctl.sock" "$seconds" "$out/rec.csv"
