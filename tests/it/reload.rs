//! Reloads by SIGHUP: a new reference applied at a boundary, a new horizon
//! refused with one line naming it, a file that does not load leaving the
//! running config; and systemd's notify-reload messages, seen by a fake
//! service manager.

use crate::daemon::RT_LOCK;
use crate::lifecycle::{final_summary, signal, wait_with_deadline};
use crate::run_assert::assert_run;
use crate::service::{
    Client, H, STATS_LAG, config_text, daemon, on_boundary, reference_changes, setup, stderr_of,
};
use std::os::unix::net::UnixDatagram;
use std::time::Duration;

#[test]
fn sighup_applies_a_new_reference_refuses_a_new_horizon_and_keeps_the_config_on_a_bad_file() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, socket, config) = setup("reload");
    let notify_path = dir.join("notify.sock");
    // Read only at the end: its queue (10 datagrams) fills up while the
    // daemon runs, which must cost the daemon nothing (its sends blocked once,
    // and `stats` got no answer from the stuck reporter).
    let notify = UnixDatagram::bind(&notify_path).unwrap();
    notify.set_nonblocking(true).unwrap();
    let rec = dir.join("rec.csv");
    let mut child = daemon(&config, 9.0, Some(&rec))
        .env("NOTIFY_SOCKET", &notify_path)
        .spawn()
        .unwrap();
    let mut c = Client::connect(&socket);
    // Each step: a new file, SIGHUP, and the tick count just before.
    let mut step = |text: String| -> f64 {
        std::thread::sleep(Duration::from_millis(1500));
        std::fs::write(&config, text).unwrap();
        let at = c.now();
        signal(&child, libc::SIGHUP);
        at
    };
    let applied = step(config_text(&socket, 5.0, [1.0, -1.0]));
    let _horizon = step(config_text(&socket, 4.0, [0.0, 1.0]));
    let _bad = step("[plant\nkind = ".into());
    let again = step(config_text(&socket, 5.0, [0.0, 1.0]));
    let status = wait_with_deadline(&mut child, 15.0).expect("ran its duration");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(0), "{stderr}");
    let s = final_summary(&stderr);
    // t, not cycles: periods skipped on late wake-ups are not run (83 in a CI run).
    assert_run!(s, s["t_s"].as_f64().unwrap() >= 8.9, "went on to the end");

    // The record: (0.5, 0), then (1, −1) from a boundary after the first
    // SIGHUP, then (0, 1) only after the last; the refused file's (0, 1)
    // never.
    let changes = reference_changes(&rec);
    assert_eq!(changes.len(), 3, "{changes:?}");
    assert_eq!(changes[1].1, [1.0, -1.0]);
    assert_eq!(changes[2].1, [0.0, 1.0]);
    for ((t, _), sent) in changes[1..].iter().zip([applied, again]) {
        assert!(on_boundary(*t), "changed at {t}");
        assert!(
            *t > sent && *t <= sent + 2.0 * H + STATS_LAG,
            "SIGHUP at {sent}, changed at {t}"
        );
    }
    // One line for each refusal, naming the key or the file's fault.
    let lines_with =
        |pat: &str| -> Vec<&str> { stderr.lines().filter(|l| l.contains(pat)).collect() };
    let errors = lines_with("\"level\":\"ERROR\"");
    assert_eq!(errors.len(), 2, "{errors:?}");
    assert!(
        errors[0].contains("reload refused: ocp.horizon changed (5.0 -> 4.0)"),
        "{}",
        errors[0]
    );
    assert!(
        errors[1].contains("reload failed") && errors[1].contains("c.toml"),
        "{}",
        errors[1]
    );
    let reloaded = lines_with("config reloaded");
    assert_eq!(reloaded.len(), 2, "{reloaded:?}");
    assert!(
        reloaded.iter().all(|l| l.contains("reference.waypoints")),
        "{reloaded:?}"
    );

    // systemd's Type=notify-reload: RELOADING=1 with MONOTONIC_USEC, then READY=1.
    let mut messages = Vec::new();
    let mut buf = [0u8; 4096];
    while let Ok(n) = notify.recv(&mut buf) {
        messages.push(String::from_utf8_lossy(&buf[..n]).to_string());
    }
    let reloading: Vec<usize> = (0..messages.len())
        .filter(|&i| messages[i].contains("RELOADING=1"))
        .collect();
    // The queue kept the first 10 messages: three of the four reloads.
    assert!(reloading.len() >= 3, "{messages:?}");
    for &i in &reloading {
        let usec: u64 = messages[i]
            .lines()
            .find_map(|l| l.strip_prefix("MONOTONIC_USEC="))
            .expect("MONOTONIC_USEC")
            .parse()
            .unwrap();
        assert!(usec > 0);
        assert_eq!(messages[i + 1], "READY=1\n", "{messages:?}");
    }
    let _ = std::fs::remove_dir_all(dir);
}
