#!/usr/bin/env python3
"""The benchmark and latency tables of scripts/bench.sh, latency.sh and soak.sh,
and the cyclictest command line that matches the daemon's fast loop.

    rhcd_tables.py cyclictest-args CONFIG SECONDS [RHCD_JSON_LOG]
        cyclictest's arguments at the fast loop's period, SCHED_FIFO priority and
        core, read from CONFIG (absent keys: the daemon's defaults, read from
        src/config/defaults.rs, so there is one source for them). With the log
        of a running `rhcd run`, it waits for the fast loop's phase there and
        puts cyclictest's deadlines 1 µs before the fast loop's (see
        `on_the_fast_loops_deadlines`).
    rhcd_tables.py latency CYCLICTEST_OUTPUT RHCD_JSON_LOG [--daemon-table [RSS_START RSS_END]]
        wake-up latency of both, measured in the same run, and their ratio.
    rhcd_tables.py plant-seat CONFIG
        the plant thread's core and priority, for scripts/latency.sh --self.
    rhcd_tables.py latency CYCLICTEST_OUTPUT CYCLICTEST_OUTPUT --self
        the same for two cyclictests (scripts/latency.sh --self).
    rhcd_tables.py phases CYCLICTEST_OUTPUT...
        one row per cyclictest output named OFFSET.txt (scripts/timer_phase.sh):
        the wake-up latency at each phase, and its p99 against the median
        phase's.
    rhcd_tables.py link INPROC_JSON_LOG LINK_JSON_LOG
        config/external.toml in process and over the link (scripts/link_bench.sh):
        tick execution, round trip, misses, trips, cost, side by side.
    rhcd_tables.py nmpc PEER_JSON
        every case of PEER_JSON (scripts/peer_nmpc.sh): rhcd's cost (`rhcd solve`)
        against the peers' best, and the cold and warm times side by side (rhcd's
        from `cargo bench --bench controller -- nmpc_`, run first).
    rhcd_tables.py ddp PEER_DDP_JSON
        every cart-pole case of PEER_DDP_JSON (scripts/peer_ddp.sh): rhcd's cold
        `rhcd solve` (iterations, cost against the stored best, the median
        solve time of 11 runs) beside Crocoddyl's BoxFDDP from the held states
        (threshold 1e-9) in the same script.
    rhcd_tables.py bench OUT_DIR
        the criterion medians (target/criterion), the latency run and the link
        table kept in OUT_DIR, as tables with the targets.

cyclictest must run with -h (histogram in µs buckets); the log is
`rhcd run --log-format json` stderr (its final summary is used).
"""
import json
import os
import re
import sys
import time
import tomllib

from rhcd_log import final_summary

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def defaults():
    """The daemon's defaults, from docs/configuration.md's key table (a test
    holds it equal to the key declarations): {"control.tick": "0.001", …}."""
    found = {}
    for line in open(os.path.join(ROOT, "docs", "configuration.md")):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 3 and cells[0].startswith("`") and cells[0].endswith("`"):
            found[cells[0].strip("`")] = cells[-1]
    return found


def fast_loop_placement(config_path):
    """(core, priority, period in µs) of the fast loop under CONFIG."""
    cfg = tomllib.load(open(config_path, "rb"))
    d = defaults()
    rt = cfg.get("realtime", {})
    core = int(rt.get("fast_core", d["realtime.fast_core"]))
    priority = int(rt.get("fast_priority", d["realtime.fast_priority"]))
    tick = float(cfg.get("control", {}).get("tick", d["control.tick"]))
    return core, priority, round(tick * 1e6)


def plant_seat(config_path):
    """(core, priority) of the plant or link thread under CONFIG."""
    cfg = tomllib.load(open(config_path, "rb"))
    d = defaults()
    rt = cfg.get("realtime", {})
    return (int(rt.get("plant_core", d["realtime.plant_core"])),
            int(rt.get("plant_priority", d["realtime.plant_priority"])))


def cyclictest_args(config_path, seconds, rhcd_log=None):
    core, priority, interval_us = fast_loop_placement(config_path)
    args = ["-m", "-q", "-p", str(priority), "-i", str(interval_us), "-t", "1",
            "-a", str(core), "-h", "20000", "-D", f"{seconds}s"]
    if rhcd_log:
        args.append(f"--secaligned={on_the_fast_loops_deadlines(rhcd_log, interval_us)}")
    return args


def on_the_fast_loops_deadlines(rhcd_log, interval_us, wait_s=30.0):
    """cyclictest's --secaligned offset (µs after each whole second of
    CLOCK_MONOTONIC) that puts its deadlines 1 µs before the fast loop's, read
    from the daemon's "fast loop deadlines" line.

    The host here delays the guest's timer interrupts in a window that drifts
    through the millisecond (scripts/timer_phase.sh), and a thread's wake-up
    tail depends on where its deadline falls in that window: two cyclictests
    at unrelated phases differed by up to 1.55x at p99 in the same 60 s. On
    the fast loop's own deadlines both are woken by the same timer
    interrupt, so what the host does is common to both and the ratio is what
    the daemon adds. 1 µs early, cyclictest's timer is first in the queue and
    it runs first: the fast loop's figure includes cyclictest's run, never
    the other way round.
    """
    if 1_000_000 % interval_us:
        sys.exit(f"a fast loop period of {interval_us} µs does not divide a second")
    start = time.monotonic()
    while time.monotonic() - start < wait_s:
        if os.path.exists(rhcd_log):
            for line in open(rhcd_log):
                if '"fast loop deadlines"' in line:
                    phase_us = json.loads(line)["phase_us"]
                    return (round(phase_us) - 1) % interval_us
        time.sleep(0.05)
    sys.exit(f"no fast loop deadlines line in {rhcd_log} after {wait_s:.0f} s")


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


def phases(paths):
    rows = []
    for path in paths:
        offset = int(os.path.basename(path).split(".")[0])
        total, q = cyclictest_quantiles(path)
        rows.append((offset, total, q))
    rows.sort()
    p99s = sorted(q[1] for _, _, q in rows)
    typical = p99s[len(p99s) // 2]
    print("| phase (µs after the whole tick) | samples | p50 | p99 | p99.9 | max | p99 / median phase's |")
    print("|---|---|---|---|---|---|---|")
    for offset, total, q in rows:
        print(f"| {offset} | {total} | " + " | ".join(f"{v:.0f}" for v in q) + f" | {q[1] / typical:.2f} |")


def latency(argv):
    ct_path, log_path, rest = argv[0], argv[1], argv[2:]
    total, ct = cyclictest_quantiles(ct_path)
    if "--self" in rest:
        # A second cyclictest where the daemon would be: the comparison's
        # own spread on this machine.
        _, ours = cyclictest_quantiles(log_path)
        print(f"cyclictest against itself, 1 µs apart; {total} samples")
        ours_name = "cyclictest in the fast loop's place"
    else:
        final = final_summary(log_path)
        ours = [final[k] for k in ("loop_latency_p50_us", "loop_latency_p99_us",
                                   "loop_latency_p999_us", "loop_latency_max_us")]
        print(f"{final['elapsed_s']:.0f} s of rhcd run; {total} cyclictest samples")
        ours_name = "rhcd fast loop"
    print()
    print(f"| wake-up latency (µs) | {ours_name} | cyclictest | ratio |")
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
                  "fallbacks", "solver_failures", "missed_periods", "non_finite_inputs", "safety_trips",
                  "loop_exec_p99_us", "solve_time_p99_us"):
            print(f"| {k} | {final[k]} |")
        if len(rss) == 2:
            print(f"| RSS at 10 s (KiB) | {rss[0]} |")
            print(f"| RSS at end (KiB) | {rss[1]} |")


def link_rows(inproc_log, link_log):
    """(measure, in process, over the link, link/in process, target, met) rows."""
    local, link = final_summary(inproc_log), final_summary(link_log)
    config = tomllib.load(open(os.path.join(ROOT, "config", "external.toml"), "rb"))
    tick_us = config["control"].get("tick", float(defaults()["control.tick"])) * 1e6
    rows = []
    e0, e1 = local["loop_exec_p99_us"], link["loop_exec_p99_us"]
    rows.append(("fast-loop tick execution p99", f"{e0:.2f} µs", f"{e1:.2f} µs",
                 f"{e1 / e0:.2f}", "≤ 10 µs", "yes" if e1 <= 10 else "**no**"))
    for q in ("p50", "p99"):
        rtt = link[f"link_rtt_{q}_us"]
        target, met = ("≤ one tick", "yes" if rtt <= tick_us else "**no**") if q == "p99" else ("", "")
        rows.append((f"round trip {q} (state sent → its input received)", "", f"{rtt:.1f} µs", "",
                     target, met))
    for key in ("deadline_misses", "safety_trips", "link_losses", "cost"):
        # An in-process run logs no link fields: it has no link to lose.
        a, b = local.get(key), link[key]
        ratio = f"{b / a:.3f}" if key == "cost" else ""
        fmt_ = (lambda v: f"{v:.4f}") if key == "cost" else str
        rows.append((key, "—" if a is None else fmt_(a), fmt_(b), ratio, "", ""))
    return rows


def link(argv):
    print("| measure | in process | over the link | link/in process | target | met |")
    print("|---|---|---|---|---|---|")
    for r in link_rows(*argv):
        print("| " + " | ".join(r) + " |")


def median(values):
    values = sorted(values)
    return values[len(values) // 2] if values else float("nan")


def nmpc_rows(peer_json):
    """Per case: rhcd's cold and warm solves (criterion medians, benches
    nmpc_cold/<case> and nmpc_warm/<case>) against the peers' (cold: the
    median over their initial guesses; warm: the same step), and the costs
    (rhcd's from `rhcd solve`)."""
    import subprocess
    import tempfile
    data = json.load(open(peer_json))
    rhcd = os.path.join(ROOT, "target", "dist", "rhcd")  # as installed
    rows = []
    for case in data["cases"]:
        name = case["name"]
        config_name = "unicycle-constrained" if case["bounded"] else "unicycle-nonlinear"
        text = open(os.path.join(ROOT, "config", f"{config_name}.toml")).read()
        text = (text.replace("step = 0.05", f"step = {5.0 / case['steps']}")
                .replace("initial_state = [6.0, 2.0, 5.0, -4.0]",
                         f"initial_state = {case['initial_output']}")
                .replace("theta0 = -1.1071487177940904", f"theta0 = {case['theta0']}"))
        with tempfile.NamedTemporaryFile("w", suffix=".toml") as f:
            f.write(text)
            f.flush()
            solved = json.loads(subprocess.run([rhcd, "solve", "--config", f.name, "--format", "json"],
                                               check=True, capture_output=True).stdout)
        cold, warm = median_ns(f"nmpc_cold/{name}") / 1e6, median_ns(f"nmpc_warm/{name}") / 1e6
        peers = case["solvers"]
        fatrop_cold = median(r["solve_ms"] for r in peers["fatrop"] if "solve_ms" in r)
        ipopt_cold = median(r["solve_ms"] for r in peers["ipopt"] if "solve_ms" in r)
        fatrop_warm = peers.get("fatrop_warm_ms", float("nan"))
        cost, best = solved["cost"], case["best_cost"]
        rows.append((name, f"{cost:.6f}", f"{best:.6f}", f"{cost / best:.6f}", str(solved["iterations"]),
                     f"{cold:.2f}", f"{fatrop_cold:.1f}", f"{ipopt_cold:.1f}", f"{cold / fatrop_cold:.3f}",
                     f"{warm:.2f}", f"{fatrop_warm:.1f}", f"{peers.get('ipopt_warm_ms', float('nan')):.1f}",
                     f"{warm / fatrop_warm:.3f}"))
    return rows


def nmpc(argv):
    print("| case | rhcd cost | peers' best | ratio | rhcd iterations | rhcd cold ms | fatrop cold ms | "
          "IPOPT cold ms | cold rhcd/fatrop | rhcd warm ms | fatrop warm ms | IPOPT warm ms | "
          "warm rhcd/fatrop |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in nmpc_rows(argv[0]):
        print("| " + " | ".join(r) + " |")


CARTPOLE_Q = (1e3, 1e3, 1e-2, 1e-2)
CARTPOLE_R = 1e-2


def sampled_cost(csv_path):
    """The peer script's closed-loop cost at the 0.02 s samples of a 1 ms
    record: sum of 0.02 (x'Qx + u'Ru) over 100 samples, plus x'Qx at 2 s
    (the last row is at 1.999 s: its state one tick on is not recorded, so
    the terminal term uses the row at 2 s when present, else the last)."""
    import csv as csvmod
    rows = list(csvmod.DictReader(open(csv_path)))
    quad = lambda r: sum(q * float(r[k]) ** 2 for q, k in zip(CARTPOLE_Q, ("p", "theta", "v", "omega")))
    stages = sum(0.02 * (quad(rows[20 * k]) + CARTPOLE_R * float(rows[20 * k]["F"]) ** 2)
                 for k in range(100))
    return stages + quad(rows[min(2000, len(rows) - 1)])


def cartpole_rows(peer_json, out):
    """Closed-loop costs of rhcd's four strategies on config/cartpole.toml
    (perfect model, and the cart 10 % heavier) beside acados', and the step
    times (criterion median of rhcd's warm step against acados' medians in
    the peer run)."""
    import subprocess
    peer = json.load(open(peer_json))["closed_loop"]
    rhcd = os.path.join(ROOT, "target", "dist", "rhcd")  # as installed
    text = open(os.path.join(ROOT, "config", "cartpole.toml")).read()
    rows = []
    for plant, extra in (("perfect", ""), ("heavy_cart", "cart_mass = 1.1\n")):
        cfg = os.path.join(out, f"cartpole-{plant}.toml")
        # The plant's parameters follow its kind line.
        open(cfg, "w").write(re.sub(r'(\[plant\]\nkind = "cartpole"[^\n]*\n)', lambda m: m.group(1) + extra, text))
        costs = {}
        for strategy in ("ideal", "unmodified", "modified", "feedback"):
            csv_path = os.path.join(out, f"cartpole-{plant}-{strategy}.csv")
            subprocess.run([rhcd, "simulate", "--config", cfg, "--strategy", strategy, "--out", csv_path],
                           check=True, capture_output=True)
            costs[strategy] = sampled_cost(csv_path)
        p = peer[plant]
        rows.append((plant, *(f"{costs[s]:.2f}" for s in ("ideal", "unmodified", "modified", "feedback")),
                     f"{p['sqp_ideal']['cost']:.2f}", f"{p['sqp_zero_first']['cost']:.2f}", f"{p['rti']['cost']:.2f}",
                     f"{costs['modified'] / p['sqp_zero_first']['cost']:.4f}"))
    warm = median_ns("cartpole_warm_step/N=40") / 1e3
    sqp = peer["perfect"]["sqp_ideal"]["solve_median_us"]
    rti = peer["perfect"]["rti"]["total_median_us"]
    return rows, (warm, sqp, rti)


def cartpole(argv):
    rows, (warm, sqp, rti) = cartpole_rows(argv[0], argv[1])
    print("| plant | rhcd ideal | rhcd unmodified | rhcd modified | rhcd feedback | acados SQP (zero delay) | "
          "acados SQP (u = 0 first interval) | acados RTI | modified / SQP u = 0 first |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    print()
    print("| step time, µs (median) | rhcd warm step (solve + sweep) | acados SQP | acados RTI | rhcd / SQP | rhcd / RTI |")
    print("|---|---|---|---|---|---|")
    print(f"| cart-pole, N = 40 | {warm:.1f} | {sqp:.1f} | {rti:.1f} | {warm / sqp:.3f} | {warm / rti:.3f} |")


def criterion_file(bench, name):
    return os.path.join(ROOT, "target", "criterion", bench.replace("/", "_"), "new", name)


def median_ns(bench):
    return json.load(open(criterion_file(bench, "estimates.json")))["median"]["point_estimate"]


def spread_ns(bench):
    """The fastest and slowest of criterion's samples of `bench` (each the
    mean time of one sample's iterations): the repeats' min and max."""
    sample = json.load(open(criterion_file(bench, "sample.json")))
    means = [t / n for t, n in zip(sample["times"], sample["iters"])]
    return min(means), max(means)


def fmt(ns):
    if ns >= 1e6:
        return f"{ns / 1e6:.2f} ms"
    return f"{ns / 1e3:.2f} µs" if ns >= 1e3 else f"{ns:.1f} ns"


def ddp_rows(peer_json, runs=11):
    """Per case: rhcd's cold solve (`rhcd solve` of config/cartpole.toml from
    the case's initial state, median time of `runs`) and BoxFDDP's."""
    import subprocess
    import tempfile
    data = json.load(open(peer_json))
    rhcd = os.path.join(ROOT, "target", "dist", "rhcd")  # as installed
    base = open(os.path.join(ROOT, "config", "cartpole.toml")).read()
    start = "initial_state = [0.0, 3.141592653589793, 0.0, 0.0]"
    assert start in base, "config/cartpole.toml's initial state moved"
    rows = []
    for case in data["cases"]:
        text = base.replace(start, f"initial_state = {json.dumps(case['initial_state'])}")
        with tempfile.NamedTemporaryFile("w", suffix=".toml") as f:
            f.write(text)
            f.flush()
            solves = [json.loads(subprocess.run([rhcd, "solve", "--config", f.name, "--format", "json"],
                                                check=True, capture_output=True).stdout)
                      for _ in range(runs)]
        ours = solves[0]
        ms = median(s["solve_time_us"] for s in solves) / 1e3
        peer = next(r for r in case["solvers"]["boxfddp_th_stop_1e-9"] if r["guess"] == "hold")
        best = case["reference_cost"]
        rows.append((case["name"], str(ours["iterations"]), f"{ours['cost'] / best:.6f}", f"{ms:.2f}",
                     str(peer["iter"]), f"{peer['cost'] / best:.6f}", f"{peer['solve_ms_median']:.2f}",
                     f"{ms / peer['solve_ms_median']:.2f}"))
    return rows


def ddp(argv):
    print("| case | rhcd iterations | rhcd cost / best | rhcd cold ms | BoxFDDP iterations | "
          "BoxFDDP cost / best | BoxFDDP cold ms | rhcd / BoxFDDP time |")
    print("|---|---|---|---|---|---|---|---|")
    for r in ddp_rows(argv[0]):
        print("| " + " | ".join(r) + " |")


def bench(argv):
    out = argv[0]
    rows = []

    def timed(ns, bench):
        """A bench's median with its samples' min–max, a daemon's figure alone."""
        if bench is None:
            return fmt(ns)
        lo, hi = spread_ns(bench)
        return f"{fmt(ns)} ({fmt(lo)}–{fmt(hi)})"

    def row(name, ours, peer=None, target=None, ok=None, bench=None, peer_bench=None):
        ratio = f"{ours / peer:.3f}" if peer else ""
        met = "" if ok is None else ("yes" if ok else "**no**")
        rows.append((name, timed(ours, bench), timed(peer, peer_bench) if peer else "", ratio,
                     target or "", met))

    def crit(bench, name, peer_bench=None, target=None, ok=None):
        ours = median_ns(bench)
        peer = median_ns(peer_bench) if peer_bench else None
        row(name, ours, peer, target, None if ok is None else ok(ours), bench, peer_bench)
        return ours

    for n in (100, 500):
        peer = f"peer_clarabel_qp/N={n}"
        crit(f"lq_solve_and_sweep_from_scratch/N={n}",
             f"LQ solve + sweep, N={n}, from scratch (peer: Clarabel QP)", peer)
        big = n == 500
        crit(f"lq_solve_and_sweep_riccati_cached/N={n}",
             f"LQ solve + sweep, N={n}, Riccati computed once (peer: Clarabel QP)", peer,
             "≤ 50 µs" if big else None, (lambda v: v <= 50e3) if big else None)
        crit(f"ne_sweep/N={n}", f"NE sweep alone, N={n}")
    crit("correction_evaluation", "one correction evaluation", None, "≤ 100 ns", lambda v: v <= 100)
    crit("fast_loop_tick", "one fast-loop tick (bench median)")
    crit("plan_handoff", "one plan handoff (ring, offer, adopt, return)")

    final = final_summary(os.path.join(out, "rhcd.log"))
    _, ct = cyclictest_quantiles(os.path.join(out, "cyclictest.txt"))
    exec99 = final["loop_exec_p99_us"] * 1e3
    row("fast-loop tick execution p99 (daemon)", exec99, None, "≤ 10 µs", exec99 <= 10e3)
    lat99, ct99 = final["loop_latency_p99_us"] * 1e3, ct[1] * 1e3
    rows.append(("wake-up latency p99 (peer: cyclictest, same run)", fmt(lat99), fmt(ct99),
                 f"{lat99 / ct99:.2f}", "ratio ≤ 1.2", "yes" if lat99 <= 1.2 * ct99 else "**no**"))
    rss = final["rss_kib"]
    rows.append(("daemon resident memory", f"{rss / 1024:.1f} MiB", "", "", "≤ 16 MiB",
                 "yes" if rss <= 16 * 1024 else "**no**"))
    crit("ddp_unicycle_warm/N=500",
         "DDP unicycle solve, N=500, warm (shifted plan in closed loop + terminal-law tail)",
         None, "≤ 2 ms", lambda v: v <= 2e6)
    crit("ddp_unicycle_cold/N=500",
         "DDP unicycle solve, N=500, cold (multi-start on the coarse grid, refined)")
    crit("ne_sweep_unicycle/N=500", "NE sweep on the unicycle, N=500")
    hand = median_ns("ddp_unicycle_warm_hand/N=500")
    crit("ddp_unicycle_warm_auto/N=500",
         "DDP unicycle warm, N=500: automatic derivatives (peer: hand-written, same run)",
         "ddp_unicycle_warm_hand/N=500", "ratio ≤ 1.3", lambda v: v <= 1.3 * hand)
    crit("cartpole_warm_step/N=40", "cart-pole warm MPC step (solve + sweep), N=40", None,
         "≤ 0.5 ms", lambda v: v <= 0.5e6)
    crit("cartpole_warm_solve/N=40",
         "cart-pole warm solve alone, N=40 (what a peer DDP's closed loop times: no sweep)")

    print("| measure | ours | peer | ours/peer | target | met |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    print()
    print(open(os.path.join(out, "latency.txt")).read())
    print(open(os.path.join(out, "link.txt")).read())
    cartpole_path = os.path.join(out, "peer_cartpole.json")
    if os.path.exists(cartpole_path):
        print()
        cartpole([cartpole_path, out])
    nmpc_path = os.path.join(out, "peer_nmpc.json")
    if os.path.exists(nmpc_path):
        nmpc([nmpc_path])
    ddp_path = os.path.join(out, "peer_ddp.json")
    if os.path.exists(ddp_path):
        print()
        ddp([ddp_path])


def main(argv):
    command, rest = argv[1], argv[2:]
    if command == "cyclictest-args":
        print(" ".join(cyclictest_args(*rest[:3])))
    elif command == "plant-seat":
        print(*plant_seat(rest[0]))
    elif command == "latency":
        latency(rest)
    elif command == "nmpc":
        nmpc(rest)
    elif command == "ddp":
        ddp(rest)
    elif command == "cartpole":
        cartpole(rest)
    elif command == "link":
        link(rest)
    elif command == "phases":
        phases(rest)
    elif command == "bench":
        bench(rest)
    else:
        sys.exit(f"unknown command {command!r}; see the docstring")


if __name__ == "__main__":
    main(sys.argv)
