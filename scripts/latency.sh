#!/usr/bin/env bash
# The fast loop's wake-up latency against cyclictest at the same period,
# priority and core (read from the config), side by side in one run, on the
# same deadlines: cyclictest's fall 1 µs before the fast loop's, so that one
# timer interrupt wakes both and what the host does to it is common to both
# (scripts/rhcd_tables.py, on_the_fast_loops_deadlines, says why).
#
#   scripts/latency.sh SECONDS [--keep DIR] [--quiet-core] [--self]
#
# --keep DIR: DIR receives both raw outputs. --quiet-core (root): the kernel
# threads that may run on any core are kept off the fast core for the run
# (scripts/quiet_core.py says why), then given back their cores. --self: a
# second cyclictest in the daemon's place, 1 µs after the first: how far two
# copies of the same program differ on this machine, the comparison's floor
# (with a third at the plant thread's seat when it shares the fast core).
set -euo pipefail
cd "$(dirname "$0")/.."
usage="usage: scripts/latency.sh SECONDS [--keep DIR] [--quiet-core] [--self]"
seconds=${1:?$usage}
shift
keep="" quiet="" self=""
while [ $# -gt 0 ]; do
  case $1 in
    --keep) keep=${2:?--keep needs a directory}; shift ;;
    --quiet-core) quiet=1 ;;
    --self) self=1 ;;
    *) echo "$usage" >&2; exit 2 ;;
  esac
  shift
done

command -v cyclictest >/dev/null 2>&1 || { apt-get update -qq && apt-get install -y -qq rt-tests >/dev/null; }
cargo build --profile dist -q
out=$(mktemp -d)
config=config/paper.toml
trap 'kill $(jobs -p) 2>/dev/null || true; [ -f "$out/moved" ] && python3 scripts/quiet_core.py restore "$out/moved"; rm -rf "$out"' EXIT
if [ -n "$quiet" ]; then
  python3 scripts/quiet_core.py move "$config" > "$out/moved"
  echo "kept off the fast core: $(awk '{print $2}' "$out/moved" | tr '\n' ' ')"
fi
if [ -n "$self" ]; then
  args=$(python3 scripts/rhcd_tables.py cyclictest-args "$config" "$seconds")
  read -r core _ period_us < <(python3 -c "import sys; sys.path.insert(0, 'scripts'); from rhcd_tables import fast_loop_placement as f; print(*f('$config'))")
  read -r plant_core plant_priority < <(python3 scripts/rhcd_tables.py plant-seat "$config")
  phase=$((RANDOM % period_us))
  # shellcheck disable=SC2086 # the arguments are words
  cyclictest $args --secaligned=$(((phase + period_us - 1) % period_us)) > "$out/cyclictest.txt" 2>&1 &
  if [ "$plant_core" = "$core" ] && [ "$plant_priority" -gt 0 ]; then
    # The plant thread's seat too, half a period before the fast loop: its
    # timer is the next one due when the two have run, as in the daemon.
    cyclictest -m -q -p "$plant_priority" -i "$period_us" -t 1 -a "$core" -D "${seconds}s" \
      --secaligned=$(((phase + period_us / 2) % period_us)) > /dev/null 2>&1 &
  fi
  # shellcheck disable=SC2086
  cyclictest $args --secaligned=$phase > "$out/stand_in.txt" 2>&1
  wait
  python3 scripts/rhcd_tables.py latency "$out/cyclictest.txt" "$out/stand_in.txt" --self
  files="cyclictest.txt stand_in.txt"
else
  # The daemon first: cyclictest starts on its deadlines at the next whole
  # second once the daemon has logged them, and stops before it.
  ./target/dist/rhcd run --config "$config" --duration "$((seconds + 2))" --log-format json 2> "$out/rhcd.log" &
  daemon=$!
  args=$(python3 scripts/rhcd_tables.py cyclictest-args "$config" "$seconds" "$out/rhcd.log")
  # shellcheck disable=SC2086
  cyclictest $args > "$out/cyclictest.txt" 2>&1
  wait $daemon
  python3 scripts/rhcd_tables.py latency "$out/cyclictest.txt" "$out/rhcd.log"
  files="cyclictest.txt rhcd.log"
fi
if [ -n "$keep" ]; then
  for f in $files; do cp "$out/$f" "$keep"/; done
fi
