//! A second stopping signal exits at once, from inside the signal handler
//! where no destructor runs: the control socket's file is removed there too,
//! so that the path is free for the next daemon without a stale file.

use crate::daemon::RT_LOCK;
use crate::lifecycle::{signal, wait_with_deadline};
use crate::service::{Client, setup, spawn, stderr_of};

#[test]
fn a_second_signal_exits_at_once_and_removes_the_control_socket() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, socket, config) = setup("second-signal");
    let mut child = spawn(&config, 30.0, None);
    Client::connect(&socket);
    std::thread::sleep(std::time::Duration::from_millis(500));
    assert!(socket.exists());
    // Two different signals, which the kernel cannot merge into one.
    signal(&child, libc::SIGINT);
    signal(&child, libc::SIGTERM);
    let status = wait_with_deadline(&mut child, 1.0).expect("exited at once");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(130), "{status:?}: {stderr}");
    assert!(
        !stderr.contains("\"kind\":\"final\""),
        "cut short: {stderr}"
    );
    assert!(!socket.exists(), "the socket file is left behind");
    // The path is free: the next daemon binds it without a stale file.
    let mut next = spawn(&config, 1.5, None);
    Client::connect(&socket);
    let status = wait_with_deadline(&mut next, 10.0).expect("ran its duration");
    assert_eq!(status.code(), Some(0), "{}", stderr_of(&mut next));
    assert!(!socket.exists());
    let _ = std::fs::remove_dir_all(dir);
}
