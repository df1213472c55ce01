//! What the two wall-clock programs say about what they do not use: the
//! daemon refuses `faults.sensor_dropout_rate` with an external plant, where
//! it would do nothing, naming the key; `rhcd plant` logs the first input it
//! refuses for each reason, once, and counts every one.

use crate::common::*;
use std::net::UdpSocket;
use std::time::Duration;

/// config/external.toml with the link on `port` and `extra` appended, in a scratch file.
fn external(name: &str, port: u16, extra: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("rhcd-said-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(repo_file("config/external.toml")).unwrap();
    let text = text.replace("127.0.0.1:7600", &format!("127.0.0.1:{port}"));
    let path = dir.join("external.toml");
    std::fs::write(&path, format!("{text}\n{extra}\n")).unwrap();
    path
}

/// The in-process plant drops samples at `faults.sensor_dropout_rate` (at
/// 1, every one: a dead sensor, which trips the daemon); a robot's samples
/// come over the link and are never dropped here. A rate with an external
/// plant is refused as a config error naming the key, at 1 as at 0.1,
/// rather than a run that goes on as if the key were not written.
#[test]
fn a_sensor_dropout_rate_with_an_external_plant_is_refused_naming_the_key() {
    let port = UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    for rate in ["0.1", "1", "1.0"] {
        let config = external(
            &format!("dropout-{rate}"),
            port,
            &format!("[faults]\nsensor_dropout_rate = {rate}"),
        );
        let out = rhcd(&[
            "run",
            "--config",
            config.to_str().unwrap(),
            "--duration",
            "0.5",
        ]);
        let stderr = String::from_utf8(out.stderr).unwrap();
        assert_eq!(out.status.code(), Some(78), "{rate}: {stderr}");
        let shown = rate.trim_end_matches(".0");
        assert!(
            stderr.starts_with(&format!(
                "rhcd: config error: faults.sensor_dropout_rate = {shown}: only the in-process plant drops samples"
            )),
            "{rate}: {stderr}"
        );
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
    }
    // Without the key the daemon runs, and says nothing of it.
    let config = external("no-dropout", port, "");
    let out = rhcd(&[
        "run",
        "--config",
        config.to_str().unwrap(),
        "--duration",
        "0.5",
    ]);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("sensor_dropout_rate"), "{stderr}");
}

#[test]
fn the_robot_logs_the_first_refused_input_of_each_reason_once() {
    // A fake daemon: the robot's states come here, its refused inputs go back.
    let daemon = UdpSocket::bind("127.0.0.1:0").unwrap();
    daemon
        .set_read_timeout(Some(Duration::from_secs(5)))
        .unwrap();
    let port = daemon.local_addr().unwrap().port();
    let config = external("robot", port, "");
    let robot = rhcd_command()
        .args([
            "plant",
            "--config",
            config.to_str().unwrap(),
            "--duration",
            "1.5",
        ])
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut buf = [0u8; 512];
    let (len, robot_addr) = daemon.recv_from(&mut buf).expect("the robot's first state");
    assert!(len > 16);
    // Three too short, three of the right size without the magic.
    let input_len = 72 + 8 * 2;
    for _ in 0..3 {
        daemon.send_to(b"RHCU", robot_addr).unwrap();
        daemon
            .send_to(&vec![0u8; input_len][..], robot_addr)
            .unwrap();
    }
    let out = robot.wait_with_output().unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let refused: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("an input refused"))
        .collect();
    assert_eq!(refused.len(), 2, "{stderr}");
    assert!(
        refused.iter().any(|l| l.contains("4 bytes, expected")),
        "{refused:?}"
    );
    assert!(
        refused.iter().all(|l| l.contains("logged once")),
        "{refused:?}"
    );
    let summary = stderr
        .lines()
        .find(|l| l.contains("robot summary"))
        .unwrap();
    assert!(summary.contains("rejected_datagrams=6"), "{summary}");
}
