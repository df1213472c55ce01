#!/usr/bin/env bash
# All benchmarks in one run: the criterion benches (ours and the Clarabel peer
# on the same problem, same machine, same process), then 30 s of the daemon
# beside cyclictest; prints one markdown table. Read ratios and medians: the
# absolute figures belong to this machine and this moment.
#
#   scripts/bench.sh [LATENCY_SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

cargo bench --bench controller -- --warm-up-time 2 --measurement-time 5 > "$out/criterion.txt" 2>&1 \
  || { cat "$out/criterion.txt"; exit 1; }
scripts/latency.sh "$seconds" --keep "$out" > "$out/latency.txt"

python3 - "$out" <<'PY'
import json, os, sys
sys.path.insert(0, "scripts")
import latency_table as lt
out = sys.argv[1]

def median_ns(bench):
    path = os.path.join("target", "criterion", bench.replace("/", "_"), "new", "estimates.json")
    return json.load(open(path))["median"]["point_estimate"]

def fmt(ns):
    if ns >= 1e6:
        return f"{ns / 1e6:.2f} ms"
    return f"{ns / 1e3:.2f} µs" if ns >= 1e3 else f"{ns:.1f} ns"

rows = []
def row(name, ours, peer=None, target=None, ok=None):
    ratio = f"{ours / peer:.3f}" if peer else ""
    met = "" if ok is None else ("yes" if ok else "**no**")
    rows.append((name, fmt(ours) if isinstance(ours, float) else ours,
                 fmt(peer) if peer else "", ratio, target or "", met))

for n in (100, 500):
    peer = median_ns(f"peer_clarabel_qp/N={n}")
    row(f"LQ solve + sweep, N={n}, from scratch (peer: Clarabel QP)", median_ns(f"lq_solve_and_sweep_from_scratch/N={n}"), peer)
    cached = median_ns(f"lq_solve_and_sweep_riccati_cached/N={n}")
    target = "≤ 50 µs" if n == 500 else None
    row(f"LQ solve + sweep, N={n}, Riccati computed once (peer: Clarabel QP)", cached, peer, target, cached <= 50e3 if n == 500 else None)
    row(f"NE sweep alone, N={n}", median_ns(f"ne_sweep/N={n}"))
corr = median_ns("correction_evaluation")
row("one correction evaluation", corr, None, "≤ 100 ns", corr <= 100)
row("one fast-loop tick (bench median)", median_ns("fast_loop_tick"))
row("one plan handoff (ring, offer, adopt, return)", median_ns("plan_handoff"))

final = lt.final_summary(os.path.join(out, "rhcd.log"))
total, ct = lt.cyclictest_quantiles(os.path.join(out, "cyclictest.txt"))
exec99 = final["loop_exec_p99_us"] * 1e3
row("fast-loop tick execution p99 (daemon)", exec99, None, "≤ 10 µs", exec99 <= 10e3)
lat99 = final["loop_latency_p99_us"] * 1e3
rows.append(("wake-up latency p99 (peer: cyclictest, same run)", fmt(lat99), fmt(ct[1] * 1e3),
             f"{lat99 / (ct[1] * 1e3):.2f}", "ratio ≤ 1.2", "yes" if lat99 <= 1.2 * ct[1] * 1e3 else "**no**"))
rss = final["rss_kib"]
rows.append(("daemon resident memory", f"{rss / 1024:.1f} MiB", "", "", "≤ 16 MiB", "yes" if rss <= 16 * 1024 else "**no**"))
warm = median_ns("ddp_unicycle_warm/N=500")
row("DDP unicycle solve, N=500, warm (shifted plan in closed loop + terminal-law tail)", warm, None, "≤ 2 ms", warm <= 2e6)
row("DDP unicycle solve, N=500, cold (u = 0)", median_ns("ddp_unicycle_cold/N=500"))
row("NE sweep on the unicycle, N=500", median_ns("ne_sweep_unicycle/N=500"))

print("| measure | ours | peer | ours/peer | target | met |")
print("|---|---|---|---|---|---|")
for r in rows:
    print("| " + " | ".join(r) + " |")
print()
print(open(os.path.join(out, "latency.txt")).read())
PY
