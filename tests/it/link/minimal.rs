//! The minimal robot of the protocol page (`docs/minimal_robot.py`, Python's
//! standard library alone) drives the daemon: a double integrator brought
//! from (1, −1) to the origin over a signed link, with nothing refused.

use super::{finish, free_port, scratch};
use crate::common::repo_file;
use crate::common::spawn_rhcd;
use crate::daemon::RT_LOCK;
use crate::lifecycle::final_summary;
use std::process::{Command, Stdio};

/// A daemon of the double integrator on `port`, signed with `key`, on a
/// 5 ms tick (a robot in Python, not scheduled in real time, keeps it) and
/// 50 ms of sample age (a test thread may be held up that long).
pub(super) fn double_integrator_config(dir: &std::path::Path, port: u16, key: &str) -> String {
    let text = format!(
        r#"[plant]
kind = "external"

[plant.robot]
kind = "double_integrator"
initial_state = [1.0, 0.0, -1.0, 0.0]

[link]
listen = "127.0.0.1:{port}"
key_file = "{key}"

[reference]
waypoints = [[0.0, 0.0]]
dwell = 100.0

[ocp]
horizon = 5.0
step = 0.05
q = [1.0, 1.0, 1.0, 1.0]
r = [1.0, 1.0]

[ocp.terminal]
kind = "chen_allgower"
kappa = 0.1

[control]
strategy = "modified"
sampling_period = 0.5
tick = 0.005

[safety]
max_sample_age = 0.05

[realtime]
fast_core = 1
plant_core = 1
optimizer_core = 0
"#
    );
    let path = dir.join(format!("di-{port}.toml"));
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_owned()
}

#[test]
fn the_pages_minimal_robot_drives_the_daemon_over_a_signed_link() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("minimal");
    let key = dir.join("link.key");
    std::fs::write(&key, b"0123456789abcdef0123456789abcdef").unwrap();
    let port = free_port();
    let config = double_integrator_config(&dir, port, key.to_str().unwrap());
    let d = spawn_rhcd(&[
        "run",
        "--config",
        &config,
        "--duration",
        "4",
        "--log-format",
        "json",
    ]);
    std::thread::sleep(std::time::Duration::from_millis(300));
    let robot = Command::new("python3")
        .arg(repo_file("docs/minimal_robot.py"))
        .args(["--daemon", &format!("127.0.0.1:{port}"), "--duration", "5"])
        .args(["--tick", "0.005"])
        .args(["--key-file", key.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let log = finish(d, 20.0);
    let out = robot.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = final_summary(&log);
    assert_eq!(s["rejected_datagrams"], 0, "{s}");
    assert_eq!(s["out_of_order"], 0, "{s}");
    assert_eq!(s["link_losses"], 0, "{s}");
    assert_eq!(s["safety_trips"], 0, "{s}");
    // Where the robot ended (it ran on, unpowered, after the daemon).
    let last: Vec<f64> = String::from_utf8(out.stdout)
        .unwrap()
        .trim()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let dist = last[0].hypot(last[2]);
    assert!(
        dist < 0.5,
        "the robot ended at {last:?}, {dist} m from the set point"
    );
    let _ = std::fs::remove_dir_all(dir);
}
