"""Joining the DDS domain as a ROS 2 robot does, with Cyclone DDS: the
participant (on this directory's cyclonedds.xml unless CYCLONEDDS_URI is set),
typed readers and writers on ROS 2 topic names, and a wait for the next
sample that ends at a deadline, so a robot keeps its own period.
"""

import os
import time

HERE = os.path.dirname(os.path.abspath(__file__))
# Before cyclonedds is imported: the C core reads it when the domain is made.
os.environ.setdefault("CYCLONEDDS_URI", "file://" + os.path.join(HERE, "cyclonedds.xml"))

from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402

from msgs import topic_name  # noqa: E402


def domain_id(cfg):
    """ros2.domain_id of the config, else ROS_DOMAIN_ID, else 0 (an empty
    ROS_DOMAIN_ID is unset, as rcl and rhcd take it)."""
    return int(cfg.get("ros2", {}).get("domain_id", os.environ.get("ROS_DOMAIN_ID") or 0))


class Node:
    """One participant with its topics: what a ROS 2 node is on the wire."""

    def __init__(self, domain, namespace="/"):
        self.participant = DomainParticipant(domain)
        self.namespace = namespace
        self.topics = {}

    def _topic(self, name, kind):
        dds_name = topic_name(name, self.namespace)
        if dds_name not in self.topics:
            self.topics[dds_name] = Topic(self.participant, dds_name, kind)
        return self.topics[dds_name]

    def writer(self, name, kind, qos):
        return DataWriter(self.participant, self._topic(name, kind), qos=qos)

    def reader(self, name, kind, qos):
        return Inbox(DataReader(self.participant, self._topic(name, kind), qos=qos), self.participant)


class Inbox:
    """A reader with a wait set: take() drains what has arrived (oldest first,
    each with the monotonic time it was taken), wait(deadline_ns) blocks until
    a sample is there or the deadline passes."""

    def __init__(self, reader, participant):
        self.reader = reader
        self.waitset = WaitSet(participant)
        self.condition = ReadCondition(reader, SampleState.Any | ViewState.Any | InstanceState.Any)
        self.waitset.attach(self.condition)

    def wait(self, deadline_ns):
        """True when data arrived before deadline_ns (time.monotonic_ns)."""
        left = deadline_ns - time.monotonic_ns()
        return left > 0 and self.waitset.wait(left) > 0

    def take(self, n=64):
        samples = self.reader.take(N=n)
        at = time.monotonic_ns()
        return [(s, at) for s in samples if getattr(s, "sample_info", None) and s.sample_info.valid_data]
