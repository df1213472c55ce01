#!/usr/bin/env python3
"""Compare the fast loop's wake-up latency with cyclictest's, measured in the
same run. Used by scripts/latency.sh and scripts/soak.sh.

    latency_table.py CYCLICTEST_OUTPUT RHCD_JSON_LOG [--daemon-table] [RSS_START RSS_END]

cyclictest must have run with -h (histogram in µs buckets); the log is
`rhcd run --log-format json` stderr (its final summary is used).
"""
import json
import sys


def cyclictest_quantiles(path):
    hist = {}
    for line in open(path):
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

    peak = max((us for us, c in hist.items() if c), default=float("nan"))
    return total, [q(0.5), q(0.99), q(0.999), float(peak)]


def final_summary(path):
    return [json.loads(l) for l in open(path) if '"kind":"final"' in l][-1]


def main(argv):
    ct_path, log_path = argv[1], argv[2]
    rest = argv[3:]
    total, ct = cyclictest_quantiles(ct_path)
    final = final_summary(log_path)
    ours = [final[k] for k in ("loop_latency_p50_us", "loop_latency_p99_us",
                               "loop_latency_p999_us", "loop_latency_max_us")]
    print(f"{final['elapsed_s']:.0f} s of rhcd run; {total} cyclictest samples")
    print()
    print("| wake-up latency (µs) | rhcd fast loop | cyclictest | ratio |")
    print("|---|---|---|---|")
    for name, a, b in zip(("p50", "p99", "p99.9", "max"), ours, ct):
        ratio = a / b if b else float("nan")
        print(f"| {name} | {a:.1f} | {b:.1f} | {ratio:.2f} |")
    if "--daemon-table" in rest:
        rss = [r for r in rest if r != "--daemon-table"]
        print()
        print("| daemon | value |")
        print("|---|---|")
        for k in ("cycles", "intervals_due", "deadline_misses", "max_consecutive_misses",
                  "fallbacks", "solver_failures", "missed_periods", "non_finite_inputs",
                  "loop_exec_p99_us", "solve_time_p99_us"):
            print(f"| {k} | {final[k]} |")
        if len(rss) == 2:
            print(f"| RSS at 10 s (KiB) | {rss[0]} |")
            print(f"| RSS at end (KiB) | {rss[1]} |")


if __name__ == "__main__":
    main(sys.argv)
