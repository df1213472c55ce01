//! The minimal robot of the protocol page (`docs/minimal_robot.py`, Python's
//! standard library alone) beside its shipped daemon (config/minimal_robot.toml):
//! a double integrator brought from (1, −1) to the origin over a signed link,
//! with nothing refused. Beside a daemon of another model it gets no input
//! (the refusal is told in the daemon's log only) and says so as it exits 1.

use super::{external_config, finish, free_port, scratch};
use crate::common::repo_file;
use crate::common::spawn_rhcd;
use crate::daemon::RT_LOCK;
use crate::lifecycle::final_summary;
use std::path::Path;
use std::process::{Child, Command, Stdio};

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// config/minimal_robot.toml, the robot's shipped daemon, on `port` and
/// signed with `key`: the double integrator on a 5 ms tick (a robot in
/// Python, not scheduled in real time, keeps it) with 50 ms of sample age.
pub(super) fn double_integrator_config(dir: &std::path::Path, port: u16, key: &str) -> String {
    let text = std::fs::read_to_string(repo_file("config/minimal_robot.toml")).unwrap();
    let (listen, unsigned) = (
        "listen = \"127.0.0.1:7600\"",
        "# key_file = \"/etc/rhcd/link.key\"",
    );
    assert!(text.contains(listen) && text.contains(unsigned), "{text}");
    let text = text
        .replace(listen, &format!("listen = \"127.0.0.1:{port}\""))
        .replace(unsigned, &format!("key_file = \"{key}\"  #"));
    let path = dir.join(format!("di-{port}.toml"));
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_owned()
}

/// The page's robot for `seconds` against 127.0.0.1:`port` on a 5 ms tick,
/// its stdout and stderr piped.
pub(super) fn python_robot(port: u16, seconds: &str, key: Option<&Path>) -> Child {
    python_robot_stepping(port, seconds, key, "0.005")
}

/// [`python_robot`] stepping (and sending a state) every `tick` seconds.
pub(super) fn python_robot_stepping(
    port: u16,
    seconds: &str,
    key: Option<&Path>,
    tick: &str,
) -> Child {
    let mut c = Command::new("python3");
    c.arg(repo_file("docs/minimal_robot.py"))
        .args([
            "--daemon",
            &format!("127.0.0.1:{port}"),
            "--duration",
            seconds,
        ])
        .args(["--tick", tick]);
    if let Some(key) = key {
        c.args(["--key-file", key.to_str().unwrap()]);
    }
    c.stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn the_pages_minimal_robot_drives_the_daemon_over_a_signed_link() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("minimal");
    let key = dir.join("link.key");
    std::fs::write(&key, b"0123456789abcdef0123456789abcdef").unwrap();
    super::key_file::owner_only(&key);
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
    let robot = python_robot(port, "5", Some(&key));
    let log = finish(d, 20.0);
    let out = robot.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(out.stderr.is_empty(), "{}", text(&out.stderr));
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

/// Beside config/external.toml (the unicycle, 5 states) the daemon refuses
/// every state and the robot hears nothing: it exits 1 with one line that
/// says so, and the daemon's log has the reason.
#[test]
fn the_minimal_robot_beside_a_daemon_of_another_model_exits_1_saying_why() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("minimal-misfit");
    let port = free_port();
    let config = external_config(&dir, port, "", "");
    let c = config.to_str().unwrap();
    // Longer than the robot, whose Python may start a second late on a busy
    // machine: the daemon listens for the whole of the robot's run.
    let d = spawn_rhcd(&["run", "--config", c, "--duration", "5"]);
    std::thread::sleep(std::time::Duration::from_millis(300));
    let out = python_robot(port, "2", None).wait_with_output().unwrap();
    let log = finish(d, 20.0);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with(&format!(
            "minimal_robot: no input in 2 s: the daemon at 127.0.0.1:{port} refused our states \
             (another model than double_integrator, 4 states and 2 inputs, or another key)"
        )),
        "{stderr}"
    );
    // Where it started: nothing moved it.
    assert_eq!(
        text(&out.stdout).trim(),
        "1.000000,0.000000,-1.000000,0.000000"
    );
    assert!(
        log.contains("refused: a model of 4 states and 2 inputs, expected 5 and 2"),
        "{log}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// With no daemon at the address, the kernel's "port unreachable" tells the
/// robot that nothing listens there, and it says that instead.
#[test]
fn the_minimal_robot_with_no_daemon_exits_1_saying_nothing_listens() {
    let port = free_port();
    let out = python_robot(port, "0.5", None).wait_with_output().unwrap();
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(
        stderr.trim_end(),
        format!("minimal_robot: no input in 0.5 s: nothing listens at 127.0.0.1:{port}")
    );
}
