//! `plant.kind = "ros2"` and `[ros2]`: the defaults docs/ros2.md gives, the
//! tables read and refused beside it, every message that cannot carry the
//! model refused naming its key, the shipped files, and hostile names and
//! numbers refused on one line ([`hostile`]).

use super::super::ros2::{CommandMessage, Ros2Spec, StateMessage, TopicQos};
use super::super::{Reloadable, catalogue, keys::ros2 as k, shipped};
use super::*;

mod domain;
mod hostile;

/// The text of the shipped config `name`.
pub(super) fn text(name: &str) -> &'static str {
    shipped::get(name).unwrap().text
}

/// The text of the shipped `name` with its `[ros2]` table replaced by
/// `body` (None: no table at all).
fn ros2_text(name: &str, body: Option<&str>) -> String {
    let text = text(name);
    let start = text.find("[ros2]").expect("a [ros2] table");
    let end = text[start..]
        .find("\n[")
        .map_or(text.len(), |i| start + i + 1);
    let table = body.map_or(String::new(), |b| format!("\n[ros2]\n{b}\n"));
    format!("{}{}\n{table}", &text[..start], &text[end..])
}

/// [`ros2_text`], parsed and validated.
pub(super) fn with_ros2(name: &str, body: Option<&str>) -> Result<Config, ConfigError> {
    parse(&ros2_text(name, body))
}

/// The `[ros2]` of `cfg`, which must be valid.
pub(super) fn spec(cfg: Result<Config, ConfigError>) -> Ros2Spec {
    cfg.unwrap().ros2.expect("a ROS 2 robot")
}

/// `MINIMAL`'s double integrator as a robot on ROS 2, with `extra` appended.
fn minimal_ros2(extra: &str) -> Result<Config, ConfigError> {
    let text = MINIMAL.replacen(
        "[plant]\nkind = \"double_integrator\"",
        "[plant]\nkind = \"ros2\"\n\n[plant.robot]\nkind = \"double_integrator\"",
        1,
    );
    parse(&format!("{text}\n{extra}"))
}

/// Every key at its default, with these messages.
fn defaults(state: StateMessage, command: CommandMessage) -> Ros2Spec {
    Ros2Spec {
        domain_id: 0,
        namespace: String::new(),
        node_name: "rhcd".into(),
        state_topic: "odom".into(),
        state,
        state_qos: TopicQos::SENSOR_DATA,
        command_topic: "cmd_vel".into(),
        command,
        command_qos: TopicQos::COMMAND,
        goal_topic: Some("goal_pose".into()),
        diagnostics_topic: Some("/diagnostics".into()),
        frame_id: "odom".into(),
        child_frame_id: "base_link".into(),
    }
}

fn joints(names: &[&str]) -> StateMessage {
    StateMessage::JointState {
        joints: names.iter().map(|n| n.to_string()).collect(),
    }
}

#[test]
fn every_key_left_out_takes_its_documented_default() {
    let odometry_twist = defaults(StateMessage::Odometry, CommandMessage::TwistStamped);
    assert_eq!(spec(with_ros2("ros2_kinematic", None)), odometry_twist);
    assert_eq!(spec(with_ros2("ros2_kinematic", Some(""))), odometry_twist);
    // The declarations say the same.
    // ros2.domain_id left out is ROS_DOMAIN_ID's, else 0 (ros2/domain.rs).
    assert_eq!(k::NAMESPACE.value(), "");
    assert_eq!(k::NODE_NAME.value(), odometry_twist.node_name);
    assert_eq!(k::STATE_TOPIC.value(), odometry_twist.state_topic);
    assert_eq!(k::STATE_RELIABILITY.value(), "best_effort");
    assert_eq!(k::STATE_DEPTH.value(), 1);
    assert_eq!(k::COMMAND_TOPIC.value(), odometry_twist.command_topic);
    assert_eq!(k::COMMAND_RELIABILITY.value(), "reliable");
    assert_eq!(k::COMMAND_DEPTH.value(), 1);
    assert_eq!(k::GOAL_TOPIC.value(), "goal_pose");
    assert_eq!(k::DIAGNOSTICS_TOPIC.value(), "/diagnostics");
    assert_eq!(k::FRAME_ID.value(), odometry_twist.frame_id);
    assert_eq!(k::CHILD_FRAME_ID.value(), odometry_twist.child_frame_id);
    // The messages by model: Odometry where it fits, else JointState; the
    // command by the inputs.
    assert_eq!(
        spec(with_ros2("ros2", None)),
        defaults(StateMessage::Odometry, CommandMessage::Wrench)
    );
    assert_eq!(
        spec(with_ros2(
            "ros2_cartpole",
            Some("state_joints = [\"cart\", \"pole\"]")
        )),
        defaults(joints(&["cart", "pole"]), CommandMessage::Float64MultiArray)
    );
    assert_eq!(
        spec(minimal_ros2("[ros2]\nstate_joints = [\"x\", \"y\"]")),
        defaults(joints(&["x", "y"]), CommandMessage::Float64MultiArray)
    );
    // "" turns the goals and the diagnostics off.
    let off = spec(with_ros2(
        "ros2",
        Some("goal_topic = \"\"\ndiagnostics_topic = \"\""),
    ));
    assert_eq!((off.goal_topic, off.diagnostics_topic), (None, None));
}

#[test]
fn a_ros2_robot_is_an_external_one_with_the_robot_of_plant_robot() {
    let ros2 = parse(text("ros2")).unwrap();
    let external = parse(text("external")).unwrap();
    assert!(ros2.plant.external);
    assert_eq!(ros2.plant, external.plant);
    assert_eq!(ros2.model, external.model);
    assert_eq!(ros2.disturbance, external.disturbance);
    assert_eq!(ros2.grid, external.grid);
    assert_eq!(ros2.ocp, external.ocp);
    assert_eq!(ros2.control, external.control);
    assert_eq!(ros2.reference, external.reference);
    assert_eq!(ros2.realtime, external.realtime);
    assert_eq!(ros2.safety, external.safety);
    assert_eq!(external.ros2, None);
    assert_eq!(parse(MINIMAL).unwrap().ros2, None);
    // The robot is a plant rhcd simulates, refused as for an external one.
    let nested = text("ros2").replacen(
        "[plant.robot]",
        "[plant.robot]\nkind = \"ros2\"\n[plant.robot.robot]",
        1,
    );
    refused(
        parse(&nested),
        &["plant.robot.kind = \"ros2\"", "a plant rhcd can simulate"],
    );
    let t = text("ros2");
    let (from, to) = (
        t.find("[plant.robot]").unwrap(),
        t.find("[disturbance]").unwrap(),
    );
    refused(
        parse(&format!("{}{}", &t[..from], &t[to..])),
        &["missing field `robot`"],
    );
}

#[test]
fn link_beside_ros2_and_ros2_beside_another_plant_are_refused_by_name() {
    refused(
        parse(&format!(
            "{}\n[link]\nlisten = \"127.0.0.1:7600\"\n",
            text("ros2")
        )),
        &["link = ", "plant.kind = \"ros2\""],
    );
    refused(parse(&format!("{}\n[link]\n", text("ros2"))), &["link = "]);
    refused(
        parse(&format!("{}\n[ros2]\n", text("external"))),
        &["ros2 = ", "\"external\""],
    );
    refused(
        with("[ros2]\ndomain_id = 1"),
        &["ros2 = ", "\"double_integrator\""],
    );
    refused(
        parse(&format!("{}\n[ros2]\n", text("cartpole"))),
        &["ros2 = ", "\"cartpole\""],
    );
    // An in-process or link config without either table is as it was.
    assert!(parse(text("external")).is_ok());
}

/// Each misfit, and the key and words its error must name.
#[test]
fn every_message_that_cannot_carry_the_model_is_refused_naming_its_key() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "ros2_cartpole",
            "state_type = \"nav_msgs/Odometry\"",
            &[
                "ros2.state_type = \"nav_msgs/Odometry\"",
                "model cartpole has states (p, theta, v, omega)",
            ],
        ),
        (
            "ros2_cartpole",
            "",
            &["ros2.state_joints = (none)", "required", "model cartpole"],
        ),
        (
            "ros2_cartpole",
            "state_type = \"sensor_msgs/JointState\"",
            &["ros2.state_joints = (none)", "required"],
        ),
        (
            "ros2_cartpole",
            "state_joints = [\"cart\", \"pole\", \"tip\"]",
            &[
                "ros2.state_joints = ",
                "3 joints carry 6 states",
                "model cartpole has 4 states",
            ],
        ),
        (
            "ros2_kinematic",
            "state_type = \"sensor_msgs/JointState\"\nstate_joints = [\"a\"]",
            &[
                "ros2.state_joints = ",
                "model kinematic_unicycle has 3 states (x, y, theta)",
            ],
        ),
        (
            "ros2_kinematic",
            "state_joints = [\"a\"]",
            &[
                "ros2.state_joints = ",
                "only with ros2.state_type = \"sensor_msgs/JointState\"",
            ],
        ),
        (
            "ros2_cartpole",
            "state_joints = [\"cart\", \"pole\"]\ncommand_type = \"geometry_msgs/Twist\"",
            &[
                "ros2.command_type = \"geometry_msgs/Twist\": carries inputs (v, omega); model cartpole has inputs (F)",
            ],
        ),
        (
            "ros2",
            "command_type = \"geometry_msgs/TwistStamped\"",
            &["ros2.command_type = ", "model unicycle has inputs (F, tau)"],
        ),
        (
            "ros2_kinematic",
            "command_type = \"geometry_msgs/Wrench\"",
            &[
                "ros2.command_type = ",
                "carries inputs (F, tau); model kinematic_unicycle has inputs (v, omega)",
            ],
        ),
        (
            "ros2",
            "state_type = \"nav_msgs/Path\"",
            &["ros2.state_type", "nav_msgs/Path", "sensor_msgs/JointState"],
        ),
        (
            "ros2",
            "command_type = \"Twist\"",
            &["ros2.command_type", "geometry_msgs/Twist"],
        ),
    ];
    for (name, body, needles) in cases {
        refused(with_ros2(name, Some(body)), needles);
    }
    refused(
        minimal_ros2("[ros2]\nstate_type = \"nav_msgs/Odometry\""),
        &[
            "ros2.state_type = ",
            "model double_integrator has states (x1, x2, x3, x4)",
        ],
    );
    refused(
        minimal_ros2(
            "[ros2]\nstate_joints = [\"x\", \"y\"]\ncommand_type = \"geometry_msgs/Wrench\"",
        ),
        &[
            "ros2.command_type = ",
            "model double_integrator has inputs (u1, u2)",
        ],
    );
    // What fits: Float64MultiArray every model, Twist the velocities,
    // Odometry a pose with or without its speeds.
    let array = "command_type = \"std_msgs/Float64MultiArray\"";
    for name in ["ros2", "ros2_kinematic"] {
        assert_eq!(
            spec(with_ros2(name, Some(array))).command,
            CommandMessage::Float64MultiArray
        );
    }
    let twist = spec(with_ros2(
        "ros2_kinematic",
        Some("command_type = \"geometry_msgs/Twist\""),
    ));
    assert_eq!(twist.command, CommandMessage::Twist);
    let joint_unicycle = with_ros2(
        "ros2_kinematic",
        Some("state_type = \"sensor_msgs/JointState\""),
    );
    refused(joint_unicycle, &["ros2.state_joints = (none)"]);
}

#[test]
fn the_shipped_files_parse_to_their_specs() {
    let cartpole = Ros2Spec {
        state_topic: "joint_states".into(),
        command_topic: "effort_controller/commands".into(),
        ..defaults(joints(&["cart", "pole"]), CommandMessage::Float64MultiArray)
    };
    for (name, expected) in [
        (
            "ros2",
            defaults(StateMessage::Odometry, CommandMessage::Wrench),
        ),
        ("ros2_cartpole", cartpole),
        (
            "ros2_kinematic",
            defaults(StateMessage::Odometry, CommandMessage::TwistStamped),
        ),
    ] {
        let cfg = shipped::get(name)
            .unwrap()
            .load(&raw::Overrides::default())
            .unwrap();
        assert!(cfg.plant.external, "{name}");
        assert_eq!(cfg.ros2, Some(expected), "{name}");
    }
    // Each runs its in-process twin's problem.
    for (ros2, twin) in [
        ("ros2_cartpole", "cartpole"),
        ("ros2_kinematic", "kinematic_unicycle"),
    ] {
        let (a, b) = (parse(text(ros2)).unwrap(), parse(text(twin)).unwrap());
        assert_eq!(
            (a.model, a.grid, a.reference),
            (b.model, b.grid, b.reference),
            "{ros2}"
        );
    }
}

#[test]
fn no_ros2_key_is_reloadable() {
    let keys: Vec<&str> = catalogue::all()
        .map(|k| k.name())
        .filter(|n| n.starts_with("ros2."))
        .collect();
    assert_eq!(keys.len(), 17);
    for key in keys {
        assert!(!Reloadable::covers(key), "{key}");
    }
    assert!(!Reloadable::covers("ros2"));
}

#[test]
fn a_reload_sees_ros2_keys_as_written_and_defaults_as_no_change() {
    let loaded = |body: Option<&str>| {
        let text = ros2_text("ros2_kinematic", body);
        let raw = super::super::parse::parse(&text, "test.toml").unwrap();
        super::super::LoadedFile::new(std::path::Path::new("test.toml"), &raw)
    };
    let absent = loaded(None);
    let none = Vec::<String>::new();
    assert_eq!(absent.changed_keys(&loaded(Some(""))), none);
    // Written, even as 0, it is a change: left out, ROS_DOMAIN_ID decides.
    assert_eq!(
        absent.changed_keys(&loaded(Some("domain_id = 0"))),
        ["ros2.domain_id"]
    );
    assert_eq!(
        absent.changed_keys(&loaded(Some("domain_id = 3"))),
        ["ros2.domain_id"]
    );
    // Nor is a [link] table of defaults a change where one is read.
    let file = |text: &str| {
        let raw = super::super::parse::parse(text, "test.toml").unwrap();
        super::super::LoadedFile::new(std::path::Path::new("test.toml"), &raw)
    };
    let t = text("external");
    let (from, to) = (
        t.find("\n[link]").unwrap(),
        t.find("\n[reference]").unwrap(),
    );
    let without = file(&format!("{}{}", &t[..from], &t[to..]));
    // external.toml's allow is its only [link] key off its default, and
    // its timeout is written (left out, one would follow the state rate).
    assert_eq!(
        without.changed_keys(&file(t)),
        ["link.allow", "link.timeout"]
    );
}
