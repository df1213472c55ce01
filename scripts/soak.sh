#!/usr/bin/env bash
# Soak the daemon on config/soak.toml for MINUTES, with cyclictest at the same
# period, priority and core (read from the config) on its deadlines in the same run, optionally beside
# `stress-ng --cpu 2`, optionally with a command on the control socket every second
# and a reload (SIGHUP) every minute; then print one table comparing their wake-up
# latency, and the daemon's counters.
#
#   scripts/soak.sh MINUTES [--stress] [--commands] [--quiet-core]
#
# --quiet-core (root): the kernel threads that may run on any core are kept
# off the fast core for the run (scripts/quiet_core.py says why).
set -euo pipefail
cd "$(dirname "$0")/.."

minutes=${1:?usage: scripts/soak.sh MINUTES [--stress] [--commands] [--quiet-core]}
shift
stress="" commands="" quiet=""
for a in "$@"; do
  case $a in
    --stress) stress=--stress ;;
    --commands) commands=--commands ;;
    --quiet-core) quiet=1 ;;
    *) echo "unknown option $a" >&2; exit 2 ;;
  esac
done
seconds=$(python3 -c "print(int(float('$minutes') * 60))")

need() { command -v "$1" >/dev/null 2>&1 || { apt-get update -qq && apt-get install -y -qq "$2" >/dev/null; }; }
need cyclictest rt-tests
[ "$stress" = "--stress" ] && need stress-ng stress-ng

cargo build --profile dist -q
out=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; [ -f "$out/moved" ] && python3 scripts/quiet_core.py restore "$out/moved"; rm -rf "$out"' EXIT
[ -n "$quiet" ] && python3 scripts/quiet_core.py move config/soak.toml > "$out/moved"

if [ "$stress" = "--stress" ]; then
  stress-ng --cpu 2 --timeout "$((seconds + 2))s" --quiet &
fi
config=config/soak.toml
if [ -n "$commands" ]; then
  # A copy with a control socket, which the reloads edit.
  sed "s|^control_socket = .*|control_socket = \"$out/ctl.sock\"|" "$config" > "$out/soak.toml"
  grep -q "^control_socket = \"$out/ctl.sock\"" "$out/soak.toml"
  config=$out/soak.toml
fi
# The daemon first: cyclictest starts on its deadlines (1 µs before them, as
# in scripts/latency.sh) at the next whole second once the daemon has logged
# them, and stops before it.
./target/dist/rhcd run --config "$config" --duration "$((seconds + 2))" --log-format json \
  2> "$out/rhcd.log" &
daemon=$!
args=$(python3 scripts/rhcd_tables.py cyclictest-args "$config" "$seconds" "$out/rhcd.log")
# shellcheck disable=SC2086 # the arguments are words
cyclictest $args > "$out/cyclictest.txt" 2>&1 &
ct=$!
if [ -n "$commands" ]; then
  python3 scripts/soak_commands.py "$out/ctl.sock" "$config" "$daemon" "$((seconds - 2))" \
    "$out/commands.json" &
fi
rss() { awk '/VmRSS/ {print $2}' "/proc/$daemon/status" 2>/dev/null || echo 0; }
sleep 10; rss_start=$(rss)
sleep $((seconds > 12 ? seconds - 12 : 1)); rss_end=$(rss)
wait $daemon
wait $ct || true

echo "soak: config/soak.toml${stress:+ beside stress-ng --cpu 2}${commands:+, a command every second, a reload every minute}"
python3 scripts/rhcd_tables.py latency "$out/cyclictest.txt" "$out/rhcd.log" --daemon-table "$rss_start" "$rss_end"
if [ -n "$commands" ]; then
  wait
  echo
  echo "commands: $(cat "$out/commands.json")"
  echo "reloads applied: $(grep -c 'config reloaded' "$out/rhcd.log" || true)," \
    "refused: $(grep -c 'reload refused\|reload failed' "$out/rhcd.log" || true)"
fi
