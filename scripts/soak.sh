#!/usr/bin/env bash
# Soak the daemon on config/soak.toml for MINUTES, with cyclictest at the same
# period (1 ms), priority (80) and core (1) in the same run, optionally beside
# `stress-ng --cpu 2`; then print one table comparing their wake-up latency.
#
#   scripts/soak.sh MINUTES [--stress]
set -euo pipefail
cd "$(dirname "$0")/.."

minutes=${1:?usage: scripts/soak.sh MINUTES [--stress]}
stress=${2:-}
seconds=$(python3 -c "print(int(float('$minutes') * 60))")

need() { command -v "$1" >/dev/null 2>&1 || { apt-get update -qq && apt-get install -y -qq "$2" >/dev/null; }; }
need cyclictest rt-tests
[ "$stress" = "--stress" ] && need stress-ng stress-ng

cargo build --release -q
out=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$out"' EXIT

if [ "$stress" = "--stress" ]; then
  stress-ng --cpu 2 --timeout "${seconds}s" --quiet &
fi
cyclictest -m -q -p 80 -i 1000 -t 1 -a 1 -h 20000 -D "${seconds}s" > "$out/cyclictest.txt" 2>&1 &
ct=$!
./target/release/rhcd run --config config/soak.toml --duration "$seconds" --log-format json \
  2> "$out/rhcd.log" &
daemon=$!
rss() { awk '/VmRSS/ {print $2}' "/proc/$daemon/status" 2>/dev/null || echo 0; }
sleep 10; rss_start=$(rss)
sleep $((seconds > 12 ? seconds - 12 : 1)); rss_end=$(rss)
wait $daemon
wait $ct || true

python3 - "$out/cyclictest.txt" "$out/rhcd.log" "$rss_start" "$rss_end" "$stress" <<'PY'
import json, sys
ct_path, log_path, rss_start, rss_end, stress = sys.argv[1:]
hist = {}
for line in open(ct_path):
    parts = line.split()
    if len(parts) == 2 and parts[0].isdigit():
        hist[int(parts[0])] = int(parts[1])
total = sum(hist.values())
def q(p):
    acc = 0
    for us in sorted(hist):
        acc += hist[us]
        if acc >= p * total:
            return float(us)
    return float("nan")
ct = [q(0.5), q(0.99), q(0.999), max((u for u, c in hist.items() if c), default=float("nan"))]
final = [json.loads(l) for l in open(log_path) if '"kind":"final"' in l][-1]
rh = [final[k] for k in ("loop_latency_p50_us", "loop_latency_p99_us", "loop_latency_p999_us", "loop_latency_max_us")]
print(f"soak: {final['elapsed_s']:.0f} s on config/soak.toml{' beside stress-ng --cpu 2' if stress else ''}; cyclictest samples: {total}")
print()
print("| wake-up latency (µs) | rhcd fast loop | cyclictest | ratio |")
print("|---|---|---|---|")
for name, a, b in zip(("p50", "p99", "p99.9", "max"), rh, ct):
    print(f"| {name} | {a:.1f} | {b:.1f} | {a / b if b else float('nan'):.2f} |")
print()
print("| daemon | value |")
print("|---|---|")
for k in ("cycles", "intervals_due", "deadline_misses", "max_consecutive_misses", "fallbacks",
          "solver_failures", "missed_periods", "non_finite_inputs", "loop_exec_p99_us", "solve_time_p99_us"):
    print(f"| {k} | {final[k]} |")
print(f"| RSS at 10 s (KiB) | {rss_start} |")
print(f"| RSS at end (KiB) | {rss_end} |")
PY
