"""Keeps the kernel's movable threads off the fast loop's core.

On a kernel without full preemption (PREEMPT_NONE or voluntary), a kernel
thread holds its core until its next preemption point, whatever the priority
of the thread it woke. On these VMs DAMON's kdamond.0 (a physical-memory
pageout scheme) runs for a median 260 us and up to 0.8 ms at a stretch, and
the fast loop woken behind it waits that long. Kernel threads that may run on
any core (kdamond, kcompactd, khugepaged, ksmd, kswapd, ...) can be moved;
the per-core ones cannot and need not be.

    python3 scripts/quiet_core.py move CONFIG > SAVED   (prints pid, name, old cores)
    python3 scripts/quiet_core.py restore SAVED
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rhcd_tables import fast_loop_placement  # noqa: E402

PF_KTHREAD = 0x00200000


def kernel_threads():
    """(pid, name) of every kernel thread."""
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = open(f"/proc/{entry}/stat").read()
        except OSError:
            continue
        name = stat[stat.index("(") + 1 : stat.rindex(")")]
        # Fields after the name: state, ppid, pgrp, session, tty, tpgid, flags.
        flags = int(stat[stat.rindex(")") + 1 :].split()[6])
        if flags & PF_KTHREAD:
            yield int(entry), name


def move(config):
    core = fast_loop_placement(config)[0]
    for pid, name in kernel_threads():
        try:
            cores = os.sched_getaffinity(pid)
            if core not in cores or len(cores) < 2:
                continue
            os.sched_setaffinity(pid, cores - {core})
        except OSError:
            continue  # bound to its cores (PF_NO_SETAFFINITY), or gone
        print(pid, name, ",".join(map(str, sorted(cores))))


def restore(saved):
    for line in open(saved):
        pid, _, cores = line.split()
        try:
            os.sched_setaffinity(int(pid), {int(c) for c in cores.split(",")})
        except OSError:
            pass  # gone meanwhile


if __name__ == "__main__":
    {"move": move, "restore": restore}[sys.argv[1]](sys.argv[2])
