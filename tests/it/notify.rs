//! systemd's notify protocol against a fake service manager: a Unix datagram
//! socket this test binds and passes in NOTIFY_SOCKET, with WATCHDOG_USEC set,
//! receiving what `rhcd run` sends (`sd_notify(3)` is the contract).

use crate::common::*;
use crate::daemon::RT_LOCK;
use crate::lifecycle::{final_summary, signal, wait_with_deadline};
use std::os::unix::net::UnixDatagram;
use std::process::Stdio;
use std::time::{Duration, Instant};

#[test]
fn ready_status_watchdog_that_pauses_on_a_stall_and_stopping() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("rhcd-notify-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let socket_path = dir.join("notify.sock");
    let _ = std::fs::remove_file(&socket_path);
    let socket = UnixDatagram::bind(&socket_path).unwrap();
    socket
        .set_read_timeout(Some(Duration::from_millis(50)))
        .unwrap();
    // The paper's example; the fast thread stalls 600 ms at t = 2 s; a
    // summary (and STATUS) every second.
    let text = std::fs::read_to_string(repo_file("config/paper.toml")).unwrap()
        + "\n[faults]\nfast_stall_ms = 600\nstart = 2.0\n\n[report]\nsummary_interval = 1.0\n";
    let config = dir.join("stall.toml");
    std::fs::write(&config, text).unwrap();
    let started = Instant::now();
    let mut child = rhcd_command()
        .args([
            "run",
            "--config",
            config.to_str().unwrap(),
            "--log-format",
            "json",
        ])
        .env("NOTIFY_SOCKET", &socket_path)
        .env("WATCHDOG_USEC", "100000") // a ping every 50 ms
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut messages: Vec<(f64, String)> = Vec::new();
    let mut buf = [0u8; 4096];
    let mut term_at = None;
    while started.elapsed() < Duration::from_secs(8) {
        if let Ok(n) = socket.recv(&mut buf) {
            let t = started.elapsed().as_secs_f64();
            let text = String::from_utf8_lossy(&buf[..n]).to_string();
            let stopping = text.contains("STOPPING=1");
            messages.push((t, text));
            if stopping {
                break;
            }
        }
        if term_at.is_none() && started.elapsed() >= Duration::from_secs(4) {
            signal(&child, libc::SIGTERM);
            term_at = Some(started.elapsed().as_secs_f64());
        }
    }
    assert!(wait_with_deadline(&mut child, 5.0).is_some());
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    let summary = final_summary(&stderr);
    let at = |what: &str| -> Vec<f64> {
        messages
            .iter()
            .filter(|(_, m)| m.contains(what))
            .map(|(t, _)| *t)
            .collect()
    };
    // READY=1 once, after the first plan (due at 0.5 s) and soon after it.
    let ready = at("READY=1");
    assert_eq!(ready.len(), 1, "{messages:?}");
    assert!((0.5..1.5).contains(&ready[0]), "READY=1 at {}", ready[0]);
    // STATUS= lines with the counters, once a second.
    let statuses: Vec<&String> = messages
        .iter()
        .map(|(_, m)| m)
        .filter(|m| m.starts_with("STATUS="))
        .collect();
    assert!(statuses.len() >= 2, "{statuses:?}");
    for s in &statuses {
        let cycles: u64 = s
            .split_whitespace()
            .find_map(|kv| {
                kv.strip_prefix("STATUS=cycles=")
                    .or_else(|| kv.strip_prefix("cycles="))
            })
            .expect("cycles=")
            .parse()
            .unwrap();
        assert!(cycles > 0, "{s}");
        assert!(
            s.contains("deadline_misses=") && s.contains("safety_trips=0"),
            "{s}"
        );
    }
    // WATCHDOG=1 every 50 ms while it runs: 0.6 s to 1.9 s holds about 26.
    let pings = at("WATCHDOG=1");
    let early = pings.iter().filter(|t| (0.6..1.9).contains(*t)).count();
    assert!(
        (18..=30).contains(&early),
        "{early} pings in 1.3 s: {pings:?}"
    );
    // During the 600 ms stall none; after it they resume.
    let gaps: Vec<(f64, f64)> = pings.windows(2).map(|w| (w[0], w[1] - w[0])).collect();
    let (stall_from, longest) = gaps
        .iter()
        .copied()
        .fold((0.0, 0.0), |a, g| if g.1 > a.1 { g } else { a });
    assert!(longest >= 0.5, "the longest gap is {longest} s: {pings:?}");
    assert!(
        (1.8..2.6).contains(&stall_from),
        "the stall began at {stall_from} s"
    );
    let others = gaps
        .iter()
        .filter(|g| g.1 < 0.5)
        .map(|g| g.1)
        .fold(0.0, f64::max);
    assert!(others <= 0.2, "a gap of {others} s outside the stall");
    assert!(
        pings.iter().any(|t| *t > stall_from + longest),
        "pings resumed"
    );
    // STOPPING=1 after SIGTERM, the last message.
    let term_at = term_at.expect("SIGTERM sent");
    let (t_stop, last) = messages.last().unwrap();
    assert!(
        last.contains("STOPPING=1") && *t_stop >= term_at,
        "{messages:?}"
    );
    // The stall was below the supervisor's 1 s: no trip, the run went on.
    assert_eq!(summary["safety_trips"], 0, "{summary}");
    assert!(
        summary["missed_periods"].as_u64().unwrap() >= 500,
        "{summary}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// What `rhcd run` sends in its first 2.5 s with `WATCHDOG_USEC` = `usec`.
fn first_messages(usec: &str) -> Vec<String> {
    let dir = std::env::temp_dir().join(format!("rhcd-notify-{usec}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let socket_path = dir.join("notify.sock");
    let _ = std::fs::remove_file(&socket_path);
    let socket = UnixDatagram::bind(&socket_path).unwrap();
    socket
        .set_read_timeout(Some(Duration::from_millis(50)))
        .unwrap();
    let mut child = rhcd_command()
        .args([
            "run",
            "--config",
            repo_file("config/paper.toml").to_str().unwrap(),
        ])
        .args(["--duration", "2.5"])
        .env("NOTIFY_SOCKET", &socket_path)
        .env("WATCHDOG_USEC", usec)
        .stderr(Stdio::null())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let (started, mut messages, mut buf) = (Instant::now(), Vec::new(), [0u8; 4096]);
    while started.elapsed() < Duration::from_secs(6) {
        if let Ok(n) = socket.recv(&mut buf) {
            let text = String::from_utf8_lossy(&buf[..n]).to_string();
            let stopping = text.contains("STOPPING=1");
            messages.push(text);
            if stopping {
                break;
            }
        }
    }
    assert!(wait_with_deadline(&mut child, 5.0).is_some());
    let _ = std::fs::remove_dir_all(dir);
    messages
}

/// READY=1 comes with a STATUS= (the first summary is 10 s away), and a
/// watchdog systemd reports as disabled (0, or 2⁶⁴ − 1) gets no pings.
#[test]
fn ready_has_a_status_and_a_disabled_watchdog_gets_no_pings() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    for usec in ["0", "18446744073709551615"] {
        let messages = first_messages(usec);
        let ready: Vec<&String> = messages.iter().filter(|m| m.contains("READY=1")).collect();
        assert_eq!(ready.len(), 1, "{messages:?}");
        assert!(ready[0].contains("STATUS=ready"), "{messages:?}");
        let pings = messages.iter().filter(|m| m.contains("WATCHDOG=1")).count();
        assert_eq!(pings, 0, "WATCHDOG_USEC={usec}: {messages:?}");
        assert!(
            messages.last().unwrap().contains("STOPPING=1"),
            "{messages:?}"
        );
    }
}

/// A `WATCHDOG_PID` that is no process id is what systemd's own
/// `sd_watchdog_enabled(3)` refuses (`-EINVAL`): the daemon names it in a
/// warning and sends no pings, rather than take it for unset and ping a
/// watchdog that may be another process's.
#[test]
fn a_watchdog_pid_that_is_no_process_id_is_named_and_gets_no_pings() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("rhcd-notify-pid-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let socket_path = dir.join("notify.sock");
    let _ = std::fs::remove_file(&socket_path);
    let socket = UnixDatagram::bind(&socket_path).unwrap();
    socket
        .set_read_timeout(Some(Duration::from_millis(50)))
        .unwrap();
    let mut child = rhcd_command()
        .args([
            "run",
            "--config",
            repo_file("config/paper.toml").to_str().unwrap(),
        ])
        .args(["--duration", "1.5"])
        .env("NOTIFY_SOCKET", &socket_path)
        .env("WATCHDOG_USEC", "100000")
        .env("WATCHDOG_PID", "xyz")
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let (started, mut messages, mut buf) = (Instant::now(), Vec::new(), [0u8; 4096]);
    while started.elapsed() < Duration::from_secs(5) {
        if let Ok(n) = socket.recv(&mut buf) {
            let text = String::from_utf8_lossy(&buf[..n]).to_string();
            let stopping = text.contains("STOPPING=1");
            messages.push(text);
            if stopping {
                break;
            }
        }
    }
    assert!(wait_with_deadline(&mut child, 5.0).is_some());
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    let _ = std::fs::remove_dir_all(dir);
    let named: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("WARN") && l.contains("WATCHDOG_PID = \"xyz\" is not a process id"))
        .collect();
    assert_eq!(named.len(), 1, "{stderr}");
    // The rest of the protocol goes on: READY=1, then STOPPING=1, no ping.
    assert!(
        messages.iter().any(|m| m.contains("READY=1")),
        "{messages:?}"
    );
    assert!(
        messages.last().unwrap().contains("STOPPING=1"),
        "{messages:?}"
    );
    let pings = messages.iter().filter(|m| m.contains("WATCHDOG=1")).count();
    assert_eq!(pings, 0, "{messages:?}");
}
