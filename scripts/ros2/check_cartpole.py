#!/usr/bin/env python3
"""Checks a cart-pole run of the daemon against a robot: the pole must have
swung up and be held, max |theta| over the last --window seconds of the
daemon's trace at most --theta (the bound the in-process swing-up is held
to), with no safety trip. Prints one table and exits 1 on a failure.

    python check_cartpole.py --trace daemon.csv --log daemon.log [--window 0.5] [--theta 0.1]
"""

import argparse
import csv
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from rhcd_log import final_summary  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--trace", required=True)
    ap.add_argument("--log", required=True)
    ap.add_argument("--window", type=float, default=0.5)
    ap.add_argument("--theta", type=float, default=0.1)
    args = ap.parse_args()
    rows = []
    with open(args.trace) as f:
        for row in csv.DictReader(f):
            rows.append((float(row["t"]), float(row["p"]), float(row["theta"])))
    if not rows:
        sys.exit("check_cartpole.py: the trace is empty")
    end = rows[-1][0]
    tail = [abs(th) for t, _, th in rows if t >= end - args.window]
    start = rows[0][2]
    s = final_summary(args.log)
    print("| run (s) | theta at start | max abs theta, last %g s | p at end | safety trips |" % args.window)
    print("|---|---|---|---|---|")
    print(f"| {end:.3f} | {start:.3f} | {max(tail):.4f} | {rows[-1][1]:.3f} | {s['safety_trips']} |")
    shown = ["deadline_misses", "intervals_due", "link_losses"] + [k for k in s if k.startswith("ros2_")]
    print(" ".join(f"{k}={s[k]}" for k in shown + ["loop_exec_p99_us"]) + f" cost={s['cost']:.4f}")
    if max(tail) > args.theta or s["safety_trips"] != 0:
        sys.exit(f"check_cartpole.py: FAILED (|theta| <= {args.theta} over the last {args.window} s "
                 "and 0 safety trips required)")


if __name__ == "__main__":
    main()
