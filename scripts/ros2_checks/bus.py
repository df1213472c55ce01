"""A Cyclone DDS participant with the readers and writers the checks use, on
the topics and QoS of docs/ros2.md (the types from scripts/ros2/msgs.py)."""

import signal
import time

import common  # noqa: F401  (sets CYCLONEDDS_URI and the path to msgs)
from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

import msgs

XCDR1 = Policy.DataRepresentation(use_cdrv0_representation=True)

# A reader that keeps everything it is sent (up to a deep history), so that an
# observer counts every command the daemon published, not only the newest.
RELIABLE_DEEP = Qos(
    Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
    Policy.History.KeepLast(10000),
    Policy.Durability.Volatile,
    XCDR1,
)


class Bus:
    def __init__(self, domain=0, namespace="/"):
        self.dp = DomainParticipant(domain)
        self.namespace = namespace
        self.topics = {}

    def topic(self, name, typ):
        key = (name, typ)
        if key not in self.topics:
            self.topics[key] = Topic(self.dp, msgs.topic_name(name, self.namespace), typ)
        return self.topics[key]

    def writer(self, name, typ, qos):
        return DataWriter(self.dp, self.topic(name, typ), qos=qos)

    def reader(self, name, typ, qos):
        return DataReader(self.dp, self.topic(name, typ), qos=qos)


def wait_matched(entity, timeout=10.0):
    """Until a writer has a subscription matched (or a reader a publication):
    discovery with RustDDS over loopback unicast takes a moment."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if isinstance(entity, DataWriter):
                n = entity.get_publication_matched_status().current_count
            else:
                n = entity.get_subscription_matched_status().current_count
        except Exception:
            n = 0
        if n > 0:
            return True
        time.sleep(0.02)
    return False


class Stop:
    """Set by SIGTERM/SIGINT: helper loops end cleanly and write their files."""

    def __init__(self):
        self.flag = False
        signal.signal(signal.SIGTERM, self._set)
        signal.signal(signal.SIGINT, self._set)

    def _set(self, *_):
        self.flag = True

    def __bool__(self):
        return self.flag
