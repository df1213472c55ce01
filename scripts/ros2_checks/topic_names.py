"""The DDS names of rhcd's topics (docs/ros2.md, "The messages"): a name is
relative to `ros2.namespace` (default "/") unless it starts with "/", and on
the wire the ROS 2 topic /odom is the DDS topic rt/odom, with the type named
nav_msgs::msg::dds_::Odometry_.

rhcd runs on config/ros2_kinematic.toml as shipped (relative names "odom",
"cmd_vel", the default "goal_pose"); Cyclone's built-in discovery topics list
every reader and writer rhcd created, with its topic and type names, and each
must be the one a ROS 2 node would use. The other checks spell their topics
from the root ("/odom"), the same topic under "/", and so test the rest.
"""

import time

import bus
import msgs
from common import Daemon, main, note, require, write_config
from cyclonedds.builtin import (
    BuiltinDataReader, BuiltinTopicDcpsPublication, BuiltinTopicDcpsSubscription,
)

WANT = {
    ("reader", "rt/odom", "nav_msgs::msg::dds_::Odometry_"),
    ("writer", "rt/cmd_vel", "geometry_msgs::msg::dds_::TwistStamped_"),
    ("reader", "rt/goal_pose", "geometry_msgs::msg::dds_::PoseStamped_"),
    ("writer", "rt/diagnostics", "diagnostic_msgs::msg::dds_::DiagnosticArray_"),
}


def body(ctx):
    path, cfg = write_config(ctx, "ros2_kinematic.toml", {}, absolute=False)
    d = Daemon(ctx, path, cfg)
    b = bus.Bus()
    subs = BuiltinDataReader(b.dp, BuiltinTopicDcpsSubscription)
    pubs = BuiltinDataReader(b.dp, BuiltinTopicDcpsPublication)
    w = b.writer("odom", msgs.Odometry, msgs.SENSOR_DATA)
    me = b.dp.guid
    seen = set()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and not WANT <= seen:
        d.alive()
        for kind, reader in (("reader", subs), ("writer", pubs)):
            for e in reader.take(N=100):
                name = e.topic_name or ""  # built-in endpoints have none
                if e.participant_key != me and name.startswith("rt"):
                    seen.add((kind, name, e.type_name))
        time.sleep(0.1)
    matched = bus.wait_matched(w, 1.0)
    note(ctx, f"rhcd's endpoints: {sorted(seen)}; a Cyclone writer on rt/odom "
              f"{'matched' if matched else 'not matched'}")
    missing = sorted(WANT - seen)
    require(not missing, f"rhcd has no endpoint on {', '.join(t for _, t, _ in missing)}, "
                         f"its topics are {', '.join(sorted({t for _, t, _ in seen}))}"
            if missing else "")
    require(matched, "a Cyclone writer on rt/odom was not matched by rhcd's state reader")
    return f"{len(seen)} endpoints under their ROS 2 DDS names, the state reader matched"


if __name__ == "__main__":
    main("topic_names", body)
