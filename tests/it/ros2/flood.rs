//! Anyone who reaches the DDS ports can send packets RustDDS cannot read,
//! and it logs a warning for each: the daemon writes at most 20 lines a
//! second of another crate's, and counts the rest. The daemon finds those
//! ports from `ROS_DOMAIN_ID`, as every ROS 2 node does.

use crate::common::*;
use crate::daemon::RT_LOCK;
use crate::lifecycle::wait_with_deadline;
use crate::service::stderr_of;
use std::net::UdpSocket;
use std::time::{Duration, Instant};

#[test]
fn a_flood_of_malformed_packets_to_the_dds_ports_leaves_the_log_small() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    // config/ros2.toml leaves ros2.domain_id out: the domain is the
    // environment's ROS_DOMAIN_ID, as any ROS 2 node's is.
    let text = std::fs::read_to_string(repo_file("config/ros2.toml")).unwrap();
    assert!(
        !text.contains("\ndomain_id"),
        "config/ros2.toml gives the domain"
    );
    // It waits for a robot that never comes, 5 s at most.
    let mut child = rhcd_command()
        .args(["run", "--config", "config/ros2.toml", "--duration", "5"])
        .current_dir(repo_file(""))
        .env("ROS_DOMAIN_ID", "45")
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1000));
    // Domain 45's ports (7400 + 250 · 45): discovery multicast, then the
    // first participant's discovery and user unicast. Each packet is an
    // RTPS header followed by a submessage that claims more bytes than
    // the packet has.
    let base = 7400 + 250 * 45;
    let ports = [base, base + 10, base + 11];
    let mut packet = b"RTPS\x02\x03\x01\x0f".to_vec();
    packet.extend_from_slice(&[7; 12]);
    packet.extend_from_slice(&[0x15, 0x01, 0xff, 0x7f, 1, 2, 3, 4]);
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let start = Instant::now();
    let mut sent = 0u64;
    while start.elapsed() < Duration::from_secs(2) {
        for p in ports {
            if socket.send_to(&packet, ("127.0.0.1", p)).is_ok() {
                sent += 1;
            }
        }
    }
    let status = wait_with_deadline(&mut child, 15.0).expect("ended at its duration");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(0), "{stderr}");
    assert!(sent > 20_000, "{sent} packets sent");
    // 3 s of RustDDS at 20 lines a second and the daemon's own lines.
    assert!(
        stderr.len() < 64 * 1024,
        "{} bytes of log for {sent} packets; the first lines:\n{}",
        stderr.len(),
        &stderr[..stderr.len().min(4000)]
    );
    assert!(
        stderr.contains("log lines of the crates logging through `log` (RustDDS) left out"),
        "the lines left out are counted: {stderr}"
    );
    assert!(stderr.contains("on domain 45,"), "{stderr}");
}

#[test]
fn a_ros_domain_id_out_of_range_stops_the_daemon_with_one_line_naming_it() {
    // No lock: it ends before it joins a domain.
    let out = rhcd_command()
        .args(["run", "--config", "config/ros2.toml", "--duration", "1"])
        .current_dir(repo_file(""))
        .env("ROS_DOMAIN_ID", "233")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(78),
        "a config error (EX_CONFIG): {stderr}"
    );
    let line = stderr
        .lines()
        .find(|l| l.contains("ROS_DOMAIN_ID"))
        .unwrap_or_else(|| panic!("no line names ROS_DOMAIN_ID: {stderr}"));
    assert!(line.contains("ROS_DOMAIN_ID = \"233\""), "{line}");
    assert!(line.contains("between 0 and 232"), "{line}");
}
