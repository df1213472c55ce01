//! Hostile `[ros2]` values: out-of-range and wrongly typed numbers, names
//! of 10 kB, names ROS 2 refuses, joints named twice: each refused on one
//! short line naming its key, and the values at the edges accepted.

use super::super::refused;
use super::{spec, with_ros2};

#[test]
fn hostile_values_are_refused_on_one_line_naming_the_key() {
    let long = "t".repeat(10_000);
    let cases: Vec<(String, &str)> = vec![
        (
            "domain_id = 233".into(),
            "ros2.domain_id = 233: must be between 0 and 232",
        ),
        ("domain_id = -1".into(), "ros2.domain_id = -1"),
        ("domain_id = 1e20".into(), "ros2.domain_id"),
        ("domain_id = 4294967296".into(), "ros2.domain_id"),
        (format!("state_topic = \"{long}\""), "ros2.state_topic = "),
        (
            format!("command_topic = \"/{long}\""),
            "ros2.command_topic = ",
        ),
        (format!("goal_topic = \"{long}\""), "ros2.goal_topic = "),
        (format!("namespace = \"/{long}\""), "ros2.namespace = "),
        (format!("node_name = \"{long}\""), "ros2.node_name = "),
        (format!("frame_id = \"{long}\""), "ros2.frame_id = "),
        ("namespace = \"//\"".into(), "ros2.namespace = \"//\""),
        ("namespace = \"/\"".into(), "ros2.namespace = \"/\""),
        ("namespace = \"robot1\"".into(), "starts with `/`"),
        ("namespace = \"/robot1/\"".into(), "ros2.namespace = "),
        ("namespace = \"/1robot\"".into(), "digit"),
        ("state_topic = \"\"".into(), "ros2.state_topic = \"\""),
        ("state_topic = \"1odom\"".into(), "digit"),
        ("state_topic = \"robot/2/odom\"".into(), "digit"),
        ("state_topic = \"odom//x\"".into(), "`//`"),
        ("state_topic = \"odom/\"".into(), "end in `/`"),
        ("state_topic = \"~/odom\"".into(), "'~'"),
        (
            "command_topic = \"{node}/cmd\"".into(),
            "ros2.command_topic = ",
        ),
        (
            "command_topic = \"cmd vel\"".into(),
            "ros2.command_topic = ",
        ),
        (
            "diagnostics_topic = \"/diagnostics/\"".into(),
            "ros2.diagnostics_topic = ",
        ),
        ("node_name = \"\"".into(), "ros2.node_name = \"\""),
        ("node_name = \"1rhcd\"".into(), "ros2.node_name = "),
        ("node_name = \"rh-cd\"".into(), "ros2.node_name = "),
        ("frame_id = \"odom\\n\"".into(), "ros2.frame_id = "),
        ("state_depth = 0".into(), "ros2.state_depth = 0"),
        ("command_depth = 1001".into(), "ros2.command_depth = 1001"),
        ("state_depth = -1".into(), "ros2.state_depth"),
        (
            "state_reliability = \"sometimes\"".into(),
            "ros2.state_reliability",
        ),
        (
            "command_reliability = true".into(),
            "ros2.command_reliability",
        ),
        ("domain = 1".into(), "unknown field `domain`"),
    ];
    for (body, needle) in &cases {
        let err = with_ros2("ros2", Some(body)).expect_err(body).to_string();
        assert_eq!(err.lines().count(), 1, "{body}: {err}");
        assert!(err.len() < 400, "{body}: {} bytes", err.len());
        assert!(err.contains(needle), "{body}: {err:?} lacks {needle:?}");
    }
    // A relative topic counts its namespace: each alone fits, together not.
    let ns = "a".repeat(200);
    let topic = "b".repeat(60);
    assert!(with_ros2("ros2", Some(&format!("namespace = \"/{ns}\""))).is_ok());
    assert!(with_ros2("ros2", Some(&format!("state_topic = \"{topic}\""))).is_ok());
    refused(
        with_ros2(
            "ros2",
            Some(&format!("namespace = \"/{ns}\"\nstate_topic = \"{topic}\"")),
        ),
        &["ros2.state_topic = ", "with its namespace"],
    );
    // At the edges: accepted.
    let edge = spec(with_ros2(
        "ros2",
        Some(
            "domain_id = 232\nnamespace = \"/robot_1/arm\"\nstate_topic = \"/abs/odom\"\nstate_depth = 1000\nnode_name = \"_rhcd2\"\nframe_id = \"\"",
        ),
    ));
    assert_eq!(
        (
            edge.domain_id,
            edge.namespace.as_str(),
            edge.state_topic.as_str(),
            edge.state_qos.depth
        ),
        (232, "/robot_1/arm", "/abs/odom", 1000)
    );
    // Joints: distinct and not empty, and a list far too long refused by its count.
    let cartpole = |j: &str| with_ros2("ros2_cartpole", Some(&format!("state_joints = {j}")));
    refused(
        cartpole("[\"cart\", \"cart\"]"),
        &["ros2.state_joints[1] = \"cart\"", "ros2.state_joints[0]"],
    );
    refused(
        cartpole("[\"\", \"pole\"]"),
        &["ros2.state_joints[0] = \"\""],
    );
    refused(cartpole("[\"cart\", 3]"), &["ros2.state_joints"]);
    let many: Vec<String> = (0..50_000).map(|i| format!("\"j{i}\"")).collect();
    refused(
        cartpole(&format!("[{}]", many.join(","))),
        &["ros2.state_joints = ", "50000 joints"],
    );
}
