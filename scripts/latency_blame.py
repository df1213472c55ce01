"""Who held the fast core while a real-time thread waited to run.

Reads an ftrace text trace of sched_waking and sched_switch on the fast core
(scripts/latency_blame.sh records one) and prints, per thread named on the
command line, the delay from its wake-up to its run (p50, p99, p99.9, max)
and, for the delays above 50 us, the task that was on the core when it was
switched in: the task it waited behind.

    python3 scripts/latency_blame.py TRACE THREAD...
"""

import collections
import re
import sys

EVENT = re.compile(r"^\s*(.{16})-(\d+)\s+\[(\d+)\]\s+\S+\s+([\d.]+):\s+(\w+):\s*(.*)$")
SLOW_US = 50.0


def events(path):
    for line in open(path):
        m = EVENT.match(line)
        if m:
            yield float(m.group(4)), m.group(5), m.group(6)


def blame(path, thread):
    woke, delays, behind = None, [], collections.Counter()
    for t, kind, args in events(path):
        if kind == "sched_waking" and f"comm={thread} " in args:
            woke = t
        elif kind == "sched_switch" and f"next_comm={thread} " in args and woke is not None:
            delay = (t - woke) * 1e6
            delays.append(delay)
            if delay > SLOW_US:
                behind[re.search(r"prev_comm=(.*?) prev_pid", args).group(1)] += 1
            woke = None
    return sorted(delays), behind


def main(path, threads):
    print(f"| thread | wake-ups | wake to run p50 / p99 / p99.9 / max (µs) | over {SLOW_US:.0f} µs | waited behind |")
    print("|---|---|---|---|---|")
    for thread in threads:
        d, behind = blame(path, thread)
        if not d:
            print(f"| {thread} | 0 | | | |")
            continue
        n = len(d)
        q = " / ".join(f"{d[min(n - 1, int(p * n))]:.0f}" for p in (0.5, 0.99, 0.999)) + f" / {d[-1]:.0f}"
        who = ", ".join(f"{name} {count}" for name, count in behind.most_common(4))
        print(f"| {thread} | {n} | {q} | {sum(behind.values())} | {who} |")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
