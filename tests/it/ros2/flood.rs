//! Anyone who reaches the DDS ports can send packets RustDDS cannot read,
//! and it logs a warning for each: the daemon writes at most 20 lines a
//! second of another crate's, and counts the rest.

use crate::common::*;
use crate::daemon::RT_LOCK;
use crate::lifecycle::wait_with_deadline;
use crate::service::stderr_of;
use std::net::UdpSocket;
use std::time::{Duration, Instant};

#[test]
fn a_flood_of_malformed_packets_to_the_dds_ports_leaves_the_log_small() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("rhcd-dds-flood-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("ros2.toml");
    let text = std::fs::read_to_string(repo_file("config/ros2.toml")).unwrap();
    assert!(text.contains("domain_id = 0 "));
    std::fs::write(&config, text.replace("domain_id = 0 ", "domain_id = 45 ")).unwrap();
    // It waits for a robot that never comes, 5 s at most.
    let mut child = spawn_rhcd(&[
        "run",
        "--config",
        config.to_str().unwrap(),
        "--duration",
        "5",
    ]);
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
    let _ = std::fs::remove_dir_all(dir);
}
