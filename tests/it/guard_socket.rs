//! The control socket under clients that hold it: half lines in every slot,
//! a client that never reads; and the socket served while the daemon waits
//! for an external robot.

use crate::ctl::ctl;
use crate::daemon::RT_LOCK;
use crate::lifecycle::{final_summary, wait_with_deadline};
use crate::service::{Client, setup, spawn, stderr_of};
use std::io::Write;
use std::os::unix::net::UnixStream;
use std::time::{Duration, Instant};

/// Eight clients hold half a line each: `stop` and `stats` are still
/// served at once, others wait for the idle limit (5 s), which frees the
/// slots; a client that never reads its replies is closed by the write
/// limit, and the daemon stops at once with its socket file removed.
#[test]
fn clients_holding_the_socket_lock_nobody_out() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, socket, config) = setup("ctl-held");
    let mut child = spawn(&config, 30.0, None);
    Client::connect(&socket);
    std::thread::sleep(Duration::from_millis(1200));
    let held: Vec<UnixStream> = (0..8)
        .map(|_| {
            let mut s = UnixStream::connect(&socket).unwrap();
            s.write_all(br#"{"cmd":"#).unwrap();
            s
        })
        .collect();
    std::thread::sleep(Duration::from_millis(200));
    let started = Instant::now();
    let (code, out) = ctl(&socket, &["stats"]);
    assert_eq!(code, Some(0), "{out}");
    assert!(out.contains("\"cycles\":"), "{out}");
    assert!(
        started.elapsed() < Duration::from_secs(3),
        "{:?}",
        started.elapsed()
    );
    // Anything else waits for a free slot.
    let (code, out) = ctl(&socket, &["pause"]);
    assert_eq!(code, Some(1), "{out}");
    assert!(out.contains("only stop and stats"), "{out}");
    // The idle limit closes the half lines and frees their slots.
    std::thread::sleep(Duration::from_millis(5500));
    let (code, out) = ctl(&socket, &["pause"]);
    assert_eq!(code, Some(0), "{out}");
    drop(held);
    // A client that sends commands and never reads: its replies fill the
    // socket's buffer, and the write limit closes it.
    let mut deaf = UnixStream::connect(&socket).unwrap();
    deaf.set_write_timeout(Some(Duration::from_secs(5)))
        .unwrap();
    let line = br#"{"cmd":"stats"}
"#
    .repeat(64);
    let flood = Instant::now();
    while flood.elapsed() < Duration::from_secs(3) && deaf.write_all(&line).is_ok() {}
    let (code, out) = ctl(&socket, &["stop"]);
    assert_eq!(code, Some(0), "{out}");
    let status = wait_with_deadline(&mut child, 5.0).expect("stopped by the command");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(0), "{stderr}");
    assert!(!socket.exists(), "the socket file is removed at exit");
    assert_eq!(final_summary(&stderr)["safety_trips"], 0);
    drop(deaf);
    let _ = std::fs::remove_dir_all(dir);
}

/// With an external plant, the socket is bound before the wait for the
/// robot: `stats` says it waits, `stop` ends the wait; a socket path in a
/// missing directory is refused at once.
#[test]
fn the_socket_is_served_while_waiting_for_the_robot() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, socket, _) = setup("ctl-waiting");
    let external = std::fs::read_to_string(crate::common::repo_file("config/external.toml"))
        .unwrap()
        .replace("127.0.0.1:7600", "127.0.0.1:7641");
    let config = dir.join("external.toml");
    let with_socket = |path: &std::path::Path| {
        format!(
            "{external}\n[service]\ncontrol_socket = \"{}\"\n",
            path.display()
        )
    };
    std::fs::write(&config, with_socket(&socket)).unwrap();
    let mut child = spawn(&config, 60.0, None);
    Client::connect(&socket);
    let (code, out) = ctl(&socket, &["stats"]);
    assert_eq!(code, Some(1), "{out}");
    assert!(out.contains("waiting for the robot"), "{out}");
    let (code, out) = ctl(&socket, &["stop"]);
    assert_eq!(code, Some(0), "{out}");
    let status = wait_with_deadline(&mut child, 3.0).expect("stopped while waiting");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(0), "{stderr}");
    assert!(!socket.exists(), "the socket file is removed");
    // A directory that does not exist: told at once, not after a robot.
    std::fs::write(&config, with_socket(&dir.join("missing/ctl.sock"))).unwrap();
    let mut child = spawn(&config, 60.0, None);
    let status = wait_with_deadline(&mut child, 3.0).expect("refused at once");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("service.control_socket"), "{stderr}");
    let _ = std::fs::remove_dir_all(dir);
}
