"""What every ROS 2 acceptance check shares: paths, a failure that is one line,
configs derived from the shipped ones, the daemon under test and its control
socket, and the helper processes (robots, observers, intruders) a check runs.

The checks are written from docs/ros2.md and docs/protocol.md alone: they
judge the daemon by what it publishes on DDS, by `ctl stats` and by its JSON
log, never by its source.
"""

import json
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.append(os.path.join(ROOT, "scripts", "ros2"))  # msgs; this directory first
RHCD = os.environ.get("RHCD", os.path.join(ROOT, "target", "release", "rhcd"))

# The loopback-only unicast discovery a Cyclone participant needs to find
# RustDDS where `lo` carries no multicast; scripts/ros2/cyclonedds.xml is the
# shipped copy, this one is used when that file is absent.
_LOOPBACK_XML = (
    '<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface name="lo"/>'
    "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><Peers>"
    '<Peer address="127.0.0.1"/></Peers><ParticipantIndex>auto</ParticipantIndex>'
    "<MaxAutoParticipantIndex>30</MaxAutoParticipantIndex></Discovery></Domain></CycloneDDS>"
)


def dds_env():
    """Set CYCLONEDDS_URI for this process and its children (kept if set)."""
    if "CYCLONEDDS_URI" not in os.environ:
        shipped = os.path.join(ROOT, "scripts", "ros2", "cyclonedds.xml")
        os.environ["CYCLONEDDS_URI"] = (
            "file://" + shipped if os.path.exists(shipped) else _LOOPBACK_XML
        )


dds_env()
os.environ["PYTHONDONTWRITEBYTECODE"] = "1"  # the helper processes leave no __pycache__


class CheckFailed(Exception):
    """A check's verdict: its message is the one line printed."""


def require(cond, why):
    if not cond:
        raise CheckFailed(why)


def main(name, body):
    """Run a check body(ctx); print `PASS name: ...` or `FAIL name: ...` (the
    one line; the numbers measured go to stderr and notes.txt in the temp dir,
    which is kept after a failure, or always with RHCD_ROS2_KEEP set)."""
    tmp = tempfile.mkdtemp(prefix=f"ros2-{name}-")
    ctx = Context(name, tmp)

    def terminated(*_):
        raise CheckFailed("stopped by SIGTERM (timed out?)")

    signal.signal(signal.SIGTERM, terminated)
    try:
        summary = body(ctx)
    except CheckFailed as e:
        ctx.close()
        print(f"FAIL {name}: {e} (files in {tmp})", flush=True)
        sys.exit(1)
    except Exception as e:  # a crash of the check is a failure too
        ctx.close()
        print(f"FAIL {name}: {type(e).__name__}: {e} (files in {tmp})", flush=True)
        sys.exit(1)
    ctx.close()
    print(f"PASS {name}: {summary}", flush=True)
    if not os.environ.get("RHCD_ROS2_KEEP"):
        shutil.rmtree(tmp, ignore_errors=True)  # a failure's files are kept


def note(ctx, line):
    """A measured number, to stderr and the check's notes file."""
    print(f"  [{ctx.name}] {line}", file=sys.stderr, flush=True)
    with open(os.path.join(ctx.tmp, "notes.txt"), "a") as f:
        f.write(line + "\n")


# ---- configs ----


def load_config(name):
    with open(os.path.join(ROOT, "config", name), "rb") as f:
        return tomllib.load(f)


def merge(base, over):
    """base with over's keys set (tables merged, the rest replaced)."""
    out = dict(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge(out[k], v)
        else:
            out[k] = v
    return out


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"no TOML for {v!r}")


def dump_toml(d, prefix=""):
    """The TOML text of a dict of tables, scalars and lists."""
    lines, tables = [], []
    for k, v in d.items():
        (tables if isinstance(v, dict) else lines).append((k, v))
    out = [f"{k} = {_toml_value(v)}" for k, v in lines]
    for k, v in tables:
        name = f"{prefix}{k}"
        out.append(f"\n[{name}]")
        out.append(dump_toml(v, name + "."))
    return "\n".join(out)


TOPIC_KEYS = ("state_topic", "command_topic", "goal_topic", "diagnostics_topic")
TOPIC_DEFAULTS = ("odom", "cmd_vel", "goal_pose", "/diagnostics")


def absolute_topics(cfg):
    """cfg with every topic name of [ros2] spelled from the root ("odom" ->
    "/odom"), the same topic under the default namespace "/" (docs/ros2.md).
    rhcd maps a relative name under "/" to the DDS topic "rt//odom", which no
    ROS 2 node subscribes to; topic_names.py checks that, the other checks
    use absolute names so as to test the rest."""
    r = dict(cfg.get("ros2", {}))
    if r.get("namespace", "/") != "/":
        return cfg
    for k, default in zip(TOPIC_KEYS, TOPIC_DEFAULTS):
        name = r.get(k, default)
        r[k] = name if name.startswith("/") else "/" + name
    return merge(cfg, {"ros2": r})


def write_config(ctx, base, over, name="rhcd.toml", drop=(), absolute=True):
    """A config derived from config/<base> with the tables in drop removed and
    over applied, in the temp dir; its control socket in the temp dir too;
    with absolute, the topic names made absolute (see absolute_topics).
    Returns (path, config dict)."""
    cfg = {k: v for k, v in load_config(base).items() if k not in drop}
    cfg = merge(cfg, over)
    cfg = merge(cfg, {"service": {"control_socket": os.path.join(ctx.tmp, "ctl.sock")}})
    if absolute:
        cfg = absolute_topics(cfg)
    path = os.path.join(ctx.tmp, name)
    with open(path, "w") as f:
        f.write(dump_toml(cfg) + "\n")
    return path, cfg


# ---- processes ----


class Context:
    """A check's temp dir and the processes it started (ended at close)."""

    def __init__(self, name, tmp):
        self.name, self.tmp = name, tmp
        self.procs = []

    def spawn(self, script, *args, name=None):
        """A helper program of this directory, in a process of its own."""
        name = name or os.path.splitext(script)[0]
        err = open(os.path.join(self.tmp, f"{name}.stderr"), "w")
        p = subprocess.Popen(
            [sys.executable, os.path.join(HERE, script), *map(str, args)],
            stdout=err, stderr=subprocess.STDOUT,
        )
        p.label = name
        self.procs.append(p)
        return p

    def path(self, name):
        return os.path.join(self.tmp, name)

    def close(self):
        for p in reversed(self.procs):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        deadline = time.monotonic() + 5
        for p in reversed(self.procs):
            try:
                p.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def read_json(path, default=None):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return default


def write_json(path, obj):
    """Atomically (a reader never sees half a file)."""
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(obj, f)
    os.replace(tmp, path)


def wait_for(what, cond, timeout, poll=0.05):
    """Poll cond() until it returns a true value; fail naming `what`."""
    deadline = time.monotonic() + timeout
    while True:
        v = cond()
        if v:
            return v
        if time.monotonic() > deadline:
            raise CheckFailed(f"{what}: not within {timeout} s")
        time.sleep(poll)


# ---- the daemon ----


class Daemon:
    """`rhcd run --config PATH --log-format json`, stderr to a file."""

    def __init__(self, ctx, config_path, cfg, record=False, name="rhcd"):
        self.ctx, self.cfg = ctx, cfg
        self.sock = cfg["service"]["control_socket"]
        self.log_path = ctx.path(f"{name}.log")
        self.log = open(self.log_path, "w")
        self.record = ctx.path(f"{name}.csv") if record else None
        argv = [RHCD, "run", "--config", config_path, "--log-format", "json"]
        if record:
            argv += ["--record", self.record]
        self.proc = subprocess.Popen(argv, stdout=self.log, stderr=subprocess.STDOUT)
        self.proc.label = "rhcd"
        ctx.procs.append(self.proc)

    def ctl(self, obj, timeout=5.0):
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        s.settimeout(timeout)
        try:
            s.connect(self.sock)
            s.sendall((json.dumps(obj) + "\n").encode())
            buf = b""
            while not buf.endswith(b"\n"):
                chunk = s.recv(65536)
                if not chunk:
                    break
                buf += chunk
        finally:
            s.close()
        return json.loads(buf)

    def stats(self):
        self.alive()
        r = self.ctl({"cmd": "stats"})
        require(r.get("ok"), f"ctl stats refused: {r}")
        return r["stats"]

    def alive(self):
        rc = self.proc.poll()
        if rc is not None:
            raise CheckFailed(f"rhcd exited {rc} during the check: {self.last_error()}")

    def wait_ready(self, timeout=20.0):
        """Until the control socket answers stats."""

        def ready():
            self.alive()
            try:
                return self.ctl({"cmd": "stats"}, timeout=1.0).get("ok")
            except (OSError, ValueError):
                return False

        wait_for("the daemon's control socket", ready, timeout, poll=0.1)

    def events(self):
        """The JSON log lines so far."""
        out = []
        with open(self.log_path) as f:
            for line in f:
                try:
                    out.append(json.loads(line))
                except ValueError:
                    out.append({"raw": line.rstrip()})
        return out

    def last_error(self):
        lines = [ln for ln in open(self.log_path).read().splitlines() if ln.strip()]
        for ln in reversed(lines):
            if "ERROR" in ln.upper():
                return ln[:300]
        return lines[-1][:300] if lines else "(no output)"

    def record_rows(self):
        """The --record CSV as dicts of floats (what is there so far)."""
        import csv

        with open(self.record) as f:
            rows = list(csv.DictReader(f))
        out = []
        for r in rows:
            try:
                out.append({k: float(v) for k, v in r.items()})
            except (TypeError, ValueError):
                pass  # a line cut short
        return out

    def stop(self):
        """ctl stop; the exit code (0 is the clean stop)."""
        self.alive()
        self.ctl({"cmd": "stop"})
        try:
            return self.proc.wait(15)
        except subprocess.TimeoutExpired:
            raise CheckFailed("rhcd did not exit within 15 s of ctl stop")


def unicycle_point(state, la):
    """The regulated point la ahead of the axle (docs/protocol.md)."""
    x, y, th = state[:3]
    return (x + la * math.cos(th), y + la * math.sin(th))
