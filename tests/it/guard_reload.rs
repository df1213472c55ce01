//! Reloads and commands checked before they are accepted: a set point or a
//! smaller envelope that would end the run is refused with its reason; a
//! whole number past 2⁶³ − 1, a FIFO, a device in place of the file, and a
//! storm of reloads leave the daemon running and its summaries on time.

use crate::daemon::RT_LOCK;
use crate::lifecycle::{final_summary, signal, wait_with_deadline};
use crate::service::{Client, config_text, setup, spawn, stderr_of};
use serde_json::Value;
use std::path::Path;
use std::time::{Duration, Instant};

/// `ctl reload` after writing `text` to `config`.
fn reload(c: &mut Client, config: &Path, text: &str) -> Value {
    std::fs::write(config, text).unwrap();
    c.send(r#"{"cmd":"reload"}"#)
}

fn error(r: &Value) -> &str {
    assert_eq!(r["ok"], false, "{r}");
    r["error"].as_str().unwrap()
}

#[test]
fn a_set_point_or_an_envelope_that_would_end_the_run_is_refused() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, socket, config) = setup("guard-envelope");
    let base = config_text(&socket, 5.0, [0.5, 0.0]);
    std::fs::write(&config, format!("{base}\n[safety]\nmax_state = 20.0\n")).unwrap();
    let mut child = spawn(&config, 8.0, None);
    let mut c = Client::connect(&socket);
    std::thread::sleep(Duration::from_millis(2500));
    // Inside the envelope of 20 but within its 10 % margin.
    let e = error(&c.send(r#"{"cmd":"setpoint","point":[19,0]}"#)).to_string();
    assert!(
        e.contains("margin of 10%") && e.contains("at most 18"),
        "{e}"
    );
    // The robot is on its way to (0.5, 0): an envelope of 0.1 does not hold it,
    // even though the new file's own set point (0, 0) is inside.
    let small = config_text(&socket, 5.0, [0.0, 0.0]) + "\n[safety]\nmax_state = 0.1\n";
    let e = error(&reload(&mut c, &config, &small)).to_string();
    assert!(
        e.starts_with("reload refused: safety.max_state = 0.1") && e.contains("the robot's state"),
        "{e}"
    );
    // A set point commanded earlier stays in force: a smaller envelope
    // must hold it too.
    assert_eq!(
        c.send(r#"{"cmd":"setpoint","point":[0.5,3.0]}"#)["ok"],
        true
    );
    let smaller = format!("{base}\n[safety]\nmax_state = 2.0\n");
    let e = error(&reload(&mut c, &config, &smaller)).to_string();
    assert!(
        e.contains("reload refused: safety.max_state = 2") && e.contains("(0.5, 3)"),
        "{e}"
    );
    // A larger one is taken.
    let larger = format!("{base}\n[safety]\nmax_state = 50.0\n");
    assert_eq!(reload(&mut c, &config, &larger)["ok"], true);
    let status = wait_with_deadline(&mut child, 15.0).expect("ran its duration");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(0), "{stderr}");
    assert_eq!(final_summary(&stderr)["safety_trips"], 0);
    let _ = std::fs::remove_dir_all(dir);
}

/// Every whole-number key may be past 2⁶³ − 1: start-up, SIGHUP and
/// `ctl reload` read it exactly, and a change of one is named.
#[test]
fn whole_numbers_past_i64_reload_exactly() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, socket, config) = setup("guard-u64");
    let with = |seed: &str| {
        config_text(&socket, 5.0, [0.5, 0.0]).replace(
            "[service]",
            &format!("[faults]\nseed = {seed}\nspike_every = 18446744073709551615\n\n[service]"),
        )
    };
    std::fs::write(&config, with("12345678901234567890")).unwrap();
    let mut child = spawn(&config, 5.0, None);
    let mut c = Client::connect(&socket);
    std::thread::sleep(Duration::from_millis(800));
    signal(&child, libc::SIGHUP);
    std::thread::sleep(Duration::from_millis(300));
    let r = reload(&mut c, &config, &with("12345678901234567891"));
    assert_eq!(r["ok"], true, "{r}");
    assert_eq!(r["changed"], serde_json::json!(["faults.seed"]), "{r}");
    let status = wait_with_deadline(&mut child, 10.0).expect("ran its duration");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    final_summary(&stderr);
    assert!(!socket.exists());
    let _ = std::fs::remove_dir_all(dir);
}

/// The file replaced by a FIFO nobody writes, or by a link to /dev/zero:
/// refused at once, SIGHUP holds nothing up, and SIGTERM stops the daemon
/// within a second.
#[test]
fn a_fifo_or_a_device_in_place_of_the_file_is_refused_at_once() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, socket, config) = setup("guard-fifo");
    let mut child = spawn(&config, 20.0, None);
    let mut c = Client::connect(&socket);
    std::thread::sleep(Duration::from_millis(800));
    std::fs::remove_file(&config).unwrap();
    std::os::unix::fs::symlink("/dev/zero", &config).unwrap();
    let e = error(&c.send(r#"{"cmd":"reload"}"#)).to_string();
    assert!(e.contains("not a regular file"), "{e}");
    std::fs::remove_file(&config).unwrap();
    let c_path = std::ffi::CString::new(config.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo(3) on a NUL-terminated path we own.
    assert_eq!(unsafe { libc::mkfifo(c_path.as_ptr(), 0o600) }, 0);
    let started = Instant::now();
    let e = error(&c.send(r#"{"cmd":"reload"}"#)).to_string();
    assert!(e.contains("not a regular file"), "{e}");
    assert!(started.elapsed() < Duration::from_millis(500));
    signal(&child, libc::SIGHUP);
    std::thread::sleep(Duration::from_millis(100));
    assert!(c.now() > 0.0, "the control socket still answers");
    let term = Instant::now();
    signal(&child, libc::SIGTERM);
    let status = wait_with_deadline(&mut child, 5.0).expect("stopped");
    assert!(
        term.elapsed() < Duration::from_secs(1),
        "{:?}",
        term.elapsed()
    );
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(0), "{stderr}");
    assert!(!socket.exists());
    let _ = std::fs::remove_dir_all(dir);
}

/// Periodic summaries every second, and a reload of
/// `report.summary_interval` every 0.3 s: they keep their schedule.
#[test]
fn a_reload_storm_keeps_the_summary_schedule() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, socket, config) = setup("guard-storm");
    let mut child = spawn(&config, 6.0, None);
    let mut c = Client::connect(&socket);
    let base = config_text(&socket, 5.0, [0.5, 0.0]);
    let storm = Instant::now();
    let mut i = 0;
    while storm.elapsed() < Duration::from_millis(4500) {
        let interval = if i % 2 == 0 { "1.1" } else { "1.0" };
        let text = base.replace(
            "summary_interval = 1.0",
            &format!("summary_interval = {interval}"),
        );
        assert_eq!(reload(&mut c, &config, &text)["ok"], true);
        std::thread::sleep(Duration::from_millis(300));
        i += 1;
    }
    let status = wait_with_deadline(&mut child, 10.0).expect("ran its duration");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(0), "{stderr}");
    let periodic: Vec<f64> = stderr
        .lines()
        .filter(|l| l.contains("\"kind\":\"periodic\""))
        .map(|l| {
            serde_json::from_str::<Value>(l).unwrap()["elapsed_s"]
                .as_f64()
                .unwrap()
        })
        .collect();
    assert!(periodic.len() >= 4, "{periodic:?}");
    let gaps = periodic.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    assert!(
        gaps < 1.3,
        "a gap of {gaps} s between summaries: {periodic:?}"
    );
    let _ = std::fs::remove_dir_all(dir);
}
