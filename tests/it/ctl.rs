//! The control socket's path (refused while another daemon listens or when
//! it is not a socket, taken over when stale, removed at the end), the
//! protocol page's command examples, and `rhcd ctl`'s replies and exit codes.

use crate::common::*;
use crate::daemon::RT_LOCK;
use crate::lifecycle::{final_summary, wait_with_deadline};
use crate::service::{Client, setup, spawn, stderr_of};
use std::path::Path;

/// `rhcd ctl --socket PATH ARGS…`: (exit code, stdout).
pub(crate) fn ctl(socket: &Path, args: &[&str]) -> (Option<i32>, String) {
    let out = rhcd_command()
        .args(["ctl", "--socket", socket.to_str().unwrap()])
        .args(args)
        .output()
        .unwrap();
    (out.status.code(), String::from_utf8(out.stdout).unwrap())
}

#[test]
fn a_live_daemons_socket_is_refused_a_stale_one_taken_over_and_a_file_left_alone() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, socket, config) = setup("ctl-socket");
    // Not a socket: refused, untouched.
    std::fs::write(&socket, "precious").unwrap();
    let mut refused = spawn(&config, 5.0, None);
    let status = wait_with_deadline(&mut refused, 10.0).expect("refused at once");
    let stderr = stderr_of(&mut refused);
    assert_eq!(status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("service.control_socket") && stderr.contains("not a socket"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(&socket).unwrap(), "precious");
    std::fs::remove_file(&socket).unwrap();
    // A live daemon's: the second daemon is refused, the first goes on.
    let mut first = spawn(&config, 20.0, None);
    Client::connect(&socket);
    let mut second = spawn(&config, 5.0, None);
    let status = wait_with_deadline(&mut second, 10.0).expect("refused at once");
    let stderr = stderr_of(&mut second);
    assert_eq!(status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("another rhcd listens there"), "{stderr}");
    let (code, out) = ctl(&socket, &["stats"]);
    assert_eq!(code, Some(0), "{out}");
    // docs/protocol.md: the summary's fields wrapped, under `stats`.
    let reply: serde_json::Value = serde_json::from_str(&out).unwrap();
    let keys: Vec<&String> = reply.as_object().unwrap().keys().collect();
    assert_eq!(keys, ["ok", "stats"], "{out}");
    assert_eq!(reply["ok"], true, "{out}");
    assert!(reply["stats"]["cycles"].as_u64().unwrap() > 0, "{out}");
    assert!(reply["stats"]["verdict"].is_string(), "{out}");
    let (code, out) = ctl(&socket, &["setpoint", "20000", "0"]);
    assert_eq!(code, Some(1), "{out}");
    assert!(out.contains("\"ok\":false"), "{out}");
    // Killed: its socket file stays behind, stale; the next daemon takes it.
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(socket.exists());
    assert_eq!(ctl(&socket, &["stats"]).0, Some(69), "nobody answers");
    let mut third = spawn(&config, 20.0, None);
    // Every example line of the protocol page's command table, but `stop`.
    let page = std::fs::read_to_string(repo_file("docs/protocol.md")).unwrap();
    let examples: Vec<&str> = page
        .lines()
        .filter_map(|l| l.strip_prefix("| `")?.split_once("` |").map(|(cmd, _)| cmd))
        .filter(|cmd| cmd.starts_with("{\"cmd\"") && !cmd.contains("stop"))
        .collect();
    assert_eq!(examples.len(), 6, "{examples:?}");
    let mut c = Client::connect(&socket);
    for line in examples {
        let r = c.send(line);
        assert_eq!(r["ok"], true, "{line}: {r}");
    }
    assert_eq!(ctl(&socket, &["pause"]).0, Some(0));
    assert_eq!(ctl(&socket, &["pause"]).0, Some(1), "already paused");
    assert_eq!(ctl(&socket, &["resume"]).0, Some(0));
    let (code, out) = ctl(&socket, &["stop"]);
    assert_eq!((code, out.trim()), (Some(0), r#"{"ok":true}"#));
    let status = wait_with_deadline(&mut third, 5.0).expect("stopped by the command");
    let stderr = stderr_of(&mut third);
    assert_eq!(status.code(), Some(0), "{stderr}");
    assert!(final_summary(&stderr)["elapsed_s"].as_f64().unwrap() < 15.0);
    assert!(!socket.exists());
    assert_eq!(ctl(&socket, &["stats"]).0, Some(69));
    let _ = std::fs::remove_dir_all(dir);
}
