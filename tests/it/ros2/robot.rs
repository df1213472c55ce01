//! A kinematic unicycle robot on its own DDS participant: it publishes
//! Odometry every 1 ms on absolute deadlines (stamps its clock's time) and
//! drives by the newest TwistStamped, zeroing after 20 ms without one.

use rhcd::os::Placement;
use rhcd::ros2::msg::{DiagnosticArray, Header, Odometry, PoseStamped, Time, TwistStamped};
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
    /// Goals (x, y) it sends on `goal_pose`, each at its time, s (in order).
    pub goals: Vec<(f64, [f64; 2])>,
    /// It steps every ms and publishes its odometry every this many steps
    /// (1: at 1 kHz; 20: at 50 Hz, as diff_drive_controller does).
    pub publish_every: u32,
}

/// What the robot saw.
pub struct Seen {
    /// Its path, one state per ms.
    pub path: Vec<[f64; 3]>,
    /// Each diagnostics status: its level, message and values' keys.
    pub diagnostics: Vec<(u8, String, Vec<String>)>,
}

/// A running robot.
pub struct Robot(JoinHandle<Seen>);

fn yaw_quaternion(theta: f64) -> (f64, f64) {
    ((theta / 2.0).sin(), (theta / 2.0).cos())
}

impl Robot {
    /// Starts it on a thread of its own.
    pub fn start(spec: RobotSpec) -> Self {
        Self(std::thread::spawn(move || run(spec)))
    }

    /// What it saw.
    pub fn join(self) -> Seen {
        self.0.join().unwrap()
    }
}

fn run(spec: RobotSpec) -> Seen {
    // A robot's driver runs in real time on a machine of its own. This one
    // shares the machine with the whole test suite, whose normal threads
    // starved it for more than `safety.max_sample_age` under load (a trip
    // in 2 of 3 runs beside `stress-ng --cpu 3`). So it takes SCHED_FIFO 60
    // on core 0: below the daemon's fast and DDS threads on core 1, above
    // every normal thread; the DDS threads started from it inherit both.
    let _refused = Placement {
        name: "robot",
        core: Some(0),
        priority: 60,
        timer_slack_ns: 0,
    }
    .apply();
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
            &Name::parse("/odom").unwrap(),
            MessageTypeName::new("nav_msgs", "Odometry"),
            &qos,
        )
        .unwrap();
    let cmd = node
        .create_topic(
            &Name::parse("/cmd_vel").unwrap(),
            MessageTypeName::new("geometry_msgs", "TwistStamped"),
            &qos,
        )
        .unwrap();
    let states = node.create_publisher::<Odometry>(&odom, None).unwrap();
    let commands = node
        .create_subscription::<TwistStamped>(&cmd, None)
        .unwrap();
    let topic = |name: &str, pkg: &str, ty: &str| {
        node.create_topic(
            &Name::parse(name).unwrap(),
            MessageTypeName::new(pkg, ty),
            &qos,
        )
        .unwrap()
    };
    let goal_topic = topic("/goal_pose", "geometry_msgs", "PoseStamped");
    let diag_topic = topic("/diagnostics", "diagnostic_msgs", "DiagnosticArray");
    let goal_pub = node
        .create_publisher::<PoseStamped>(&goal_topic, None)
        .unwrap();
    let diagnostics = node
        .create_subscription::<DiagnosticArray>(&diag_topic, None)
        .unwrap();
    let mut seen = Vec::new();
    let mut goals = spec.goals.into_iter().peekable();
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
        while let Ok(Some((d, _))) = diagnostics.take() {
            for status in d.status {
                seen.push((
                    status.level,
                    status.message,
                    status.values.into_iter().map(|kv| kv.key).collect(),
                ));
            }
        }
        while let Some((_, [gx, gy])) =
            goals.next_if(|(at, _)| start.elapsed().as_secs_f64() >= *at)
        {
            let mut g = PoseStamped::default();
            g.header.frame_id = "odom".into();
            (g.pose.position.x, g.pose.position.y) = (gx, gy);
            goal_pub.publish(g).unwrap();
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
        if k.is_multiple_of(spec.publish_every) {
            let _ = states.publish(m);
        }
        if let Some(wait) = deadline.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
    }
    Seen {
        path,
        diagnostics: seen,
    }
}
