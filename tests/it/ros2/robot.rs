//! A kinematic unicycle robot on its own DDS participant: it publishes
//! Odometry every 1 ms on absolute deadlines (stamps its clock's time) and
//! drives by the newest TwistStamped, zeroing after 20 ms without one.

use rhcd::ros2::msg::{Header, Odometry, Time, TwistStamped};
use ros2_client::{Context, MessageTypeName, Name, NodeName, NodeOptions, QosProfile};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// What the robot is.
pub struct RobotSpec {
    /// Its DDS domain.
    pub domain: u16,
    /// Its initial (x, y, θ).
    pub x0: [f64; 3],
    /// How long it runs, s.
    pub seconds: f64,
}

/// A running robot.
pub struct Robot(JoinHandle<Vec<[f64; 3]>>);

fn yaw_quaternion(theta: f64) -> (f64, f64) {
    ((theta / 2.0).sin(), (theta / 2.0).cos())
}

impl Robot {
    /// Starts it on a thread of its own.
    pub fn start(spec: RobotSpec) -> Self {
        Self(std::thread::spawn(move || run(spec)))
    }

    /// Its path, one state per ms.
    pub fn join(self) -> Vec<[f64; 3]> {
        self.0.join().unwrap()
    }
}

fn run(spec: RobotSpec) -> Vec<[f64; 3]> {
    let participant = rustdds::DomainParticipantBuilder::new(spec.domain)
        .build()
        .unwrap();
    let context = Context::from_domain_participant(participant).unwrap();
    let mut node = context
        .new_node(NodeName::new("/", "robot").unwrap(), NodeOptions::new())
        .unwrap();
    let qos = QosProfile::publisher_default();
    let odom = node
        .create_topic(
            &Name::parse("odom").unwrap(),
            MessageTypeName::new("nav_msgs", "Odometry"),
            &qos,
        )
        .unwrap();
    let cmd = node
        .create_topic(
            &Name::parse("cmd_vel").unwrap(),
            MessageTypeName::new("geometry_msgs", "TwistStamped"),
            &qos,
        )
        .unwrap();
    let states = node.create_publisher::<Odometry>(&odom, None).unwrap();
    let commands = node
        .create_subscription::<TwistStamped>(&cmd, None)
        .unwrap();
    let (mut x, mut y, mut th) = (spec.x0[0], spec.x0[1], spec.x0[2]);
    let (mut v, mut w) = (0.0, 0.0);
    let mut last_cmd = Instant::now();
    let start = Instant::now();
    let dt = 0.001;
    let mut path = Vec::new();
    let mut k = 0u32;
    while start.elapsed().as_secs_f64() < spec.seconds {
        k += 1;
        let deadline = start + Duration::from_millis(u64::from(k));
        while let Ok(Some((c, _))) = commands.take() {
            (v, w) = (c.twist.linear.x, c.twist.angular.z);
            last_cmd = Instant::now();
        }
        if last_cmd.elapsed() > Duration::from_millis(20) {
            (v, w) = (0.0, 0.0);
        }
        x += dt * v * th.cos();
        y += dt * v * th.sin();
        th += dt * w;
        path.push([x, y, th]);
        let mut m = Odometry {
            header: Header {
                stamp: Time::from_ns(start.elapsed().as_nanos() as u64 + 1),
                frame_id: "odom".into(),
            },
            child_frame_id: "base_link".into(),
            ..Odometry::default()
        };
        let (qz, qw) = yaw_quaternion(th);
        m.pose.pose.position.x = x;
        m.pose.pose.position.y = y;
        m.pose.pose.orientation.z = qz;
        m.pose.pose.orientation.w = qw;
        m.twist.twist.linear.x = v;
        m.twist.twist.angular.z = w;
        let _ = states.publish(m);
        if let Some(wait) = deadline.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
    }
    path
}
