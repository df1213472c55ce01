//! The `rhcd run` process as an operator meets it: signals, exit codes,
//! the final summary, the record, and a 60 s soak. Each test holds the
//! daemon tests' RT_LOCK, so that only one daemon takes the cores at a time.

use crate::common::*;
use crate::daemon::RT_LOCK;
use crate::run_assert::assert_run;

pub fn spawn_daemon(config: &str, extra: &[&str]) -> std::process::Child {
    rhcd_command()
        .args([
            "run",
            "--config",
            repo_file(config).to_str().unwrap(),
            "--log-format",
            "json",
        ])
        .args(extra)
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap()
}

pub fn signal(child: &std::process::Child, sig: i32) {
    // SAFETY: plain kill(2) on our own child.
    assert_eq!(unsafe { libc::kill(child.id() as i32, sig) }, 0);
}

/// The fields of the final summary in a JSON log.
pub fn final_summary(stderr: &str) -> serde_json::Value {
    let line = stderr
        .lines()
        .rfind(|l| l.contains("\"kind\":\"final\""))
        .unwrap_or_else(|| panic!("no final summary in {stderr}"));
    serde_json::from_str(line).unwrap()
}

pub fn wait_with_deadline(
    child: &mut std::process::Child,
    seconds: f64,
) -> Option<std::process::ExitStatus> {
    let start = std::time::Instant::now();
    while start.elapsed().as_secs_f64() < seconds {
        if let Some(status) = child.try_wait().unwrap() {
            return Some(status);
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    None
}

#[test]
fn sigterm_stops_within_a_second_with_a_final_summary_and_a_flushed_record() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("rhcd-sig-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let record = dir.join("rec.csv");
    let mut child = spawn_daemon("config/paper.toml", &["--record", record.to_str().unwrap()]);
    std::thread::sleep(std::time::Duration::from_secs(2));
    signal(&child, libc::SIGTERM);
    let status = wait_with_deadline(&mut child, 1.0).expect("stopped within 1 s");
    assert_eq!(status.code(), Some(0));
    let mut stderr = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    let summary = final_summary(&stderr);
    for field in [
        "cycles",
        "deadline_misses",
        "max_consecutive_misses",
        "fallbacks",
        "solver_failures",
        "loop_latency_p50_us",
        "loop_latency_p99_us",
        "loop_latency_max_us",
        "loop_exec_p99_us",
        "solve_time_p50_us",
        "solve_time_p99_us",
        "solve_time_max_us",
        "pred_error_max",
    ] {
        assert_run!(summary, summary[field].is_number(), "{field} missing");
    }
    let cycles = summary["cycles"].as_u64().unwrap();
    assert!(
        (1_500..2_100).contains(&cycles),
        "{cycles} ticks in about 2 s"
    );
    let rows = std::fs::read_to_string(&record).unwrap().lines().count() as u64 - 1;
    assert_eq!(summary["dropped_reports"].as_u64(), Some(0));
    assert_eq!(rows, cycles, "every tick recorded and flushed");
}

#[test]
fn a_second_signal_exits_at_once() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    // The first signal starts the clean stop; a second one landing before it
    // completes exits at once with 130 (signal-hook's conditional shutdown).
    // Two different signals, so that the kernel cannot merge them into one
    // pending signal: SIGINT is delivered first and sets the stop flag, the
    // SIGTERM behind it finds the flag set.
    let mut child = spawn_daemon("config/paper.toml", &[]);
    std::thread::sleep(std::time::Duration::from_millis(500));
    signal(&child, libc::SIGINT);
    signal(&child, libc::SIGTERM);
    let status = wait_with_deadline(&mut child, 1.0).expect("exited");
    let mut stderr = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    assert_eq!(status.code(), Some(130), "{status:?}: {stderr}");
    // The clean stop was cut short: it never wrote its final summary.
    assert!(!stderr.contains("\"kind\":\"final\""), "{stderr}");
}

#[test]
fn run_refuses_ideal_and_bad_configs_with_exit_78_before_starting() {
    let dir = std::env::temp_dir().join(format!("rhcd-run78-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(repo_file("config/paper.toml")).unwrap();
    for (from, to, needle) in [
        (
            "strategy = \"modified\"",
            "strategy = \"ideal\"",
            "control.strategy = \"ideal\"",
        ),
        (
            "[simulation]",
            "[faults]\nfailure_rate = 2.0\n[simulation]",
            "faults.failure_rate = 2",
        ),
        (
            "[simulation]",
            "[realtime]\nfast_priority = 120\n[simulation]",
            "realtime.fast_priority = 120",
        ),
    ] {
        let path = dir.join("bad.toml");
        std::fs::write(&path, text.replace(from, to)).unwrap();
        let record = dir.join("never.csv");
        let out = rhcd(&[
            "run",
            "--config",
            path.to_str().unwrap(),
            "--duration",
            "1",
            "--record",
            record.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8(out.stderr).unwrap();
        assert_eq!(out.status.code(), Some(78), "{stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(stderr.contains(needle), "{stderr}");
        assert!(!record.exists());
    }
}

fn rss_kib(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[test]
fn short_soak_lives_keeps_its_memory_and_meets_its_deadlines() {
    // The tests' soak: 30 s of config/soak.toml (moving set point, gusts),
    // its memory watched for the 20 s after warm-up; scripts/soak.sh runs
    // the long ones (an hour, under stress, with commands).
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let seconds = 30;
    let mut child = spawn_daemon("config/soak.toml", &["--duration", &seconds.to_string()]);
    let pid = child.id();
    let mut rss = Vec::new();
    for _ in 0..seconds - 1 {
        std::thread::sleep(std::time::Duration::from_secs(1));
        assert!(child.try_wait().unwrap().is_none(), "the daemon died early");
        rss.push(rss_kib(pid).unwrap());
    }
    let status = wait_with_deadline(&mut child, 5.0).expect("ended at its duration");
    assert_eq!(status.code(), Some(0));
    let mut stderr = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    let s = final_summary(&stderr);
    // Where in each 1 ms period the fast loop wakes, which scripts/latency.sh
    // and soak.sh read to put cyclictest on the same deadlines.
    let phase = stderr
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .find(|v| v["message"] == "fast loop deadlines")
        .and_then(|v| v["phase_us"].as_f64())
        .expect("the fast loop's phase is logged");
    assert!((0.0..1000.0).contains(&phase), "phase {phase} µs");
    let warm = rss[9];
    let peak = *rss[9..].iter().max().unwrap();
    assert!(
        peak - warm < 1024,
        "RSS grew {} KiB after warm-up ({warm} → {peak})",
        peak - warm
    );
    assert_run!(s, s["non_finite_inputs"].as_u64() == Some(0));
    let (misses, due) = (
        s["deadline_misses"].as_u64().unwrap(),
        s["intervals_due"].as_u64().unwrap(),
    );
    // 30 s at h = 0.5 s is 60 intervals, less the first plan's; a miss in
    // 1 % of them is none.
    assert_run!(s, due >= 55);
    assert!(misses * 100 <= due, "{misses} misses in {due} intervals");
    // It kept tracking: the set point jumps 2 m every 4 s; the cost's
    // integrand, |x − r|² + |u|² (Q = R = I), stays near what one jump costs (9.9 in a 20 s run here).
    assert_run!(s, s["max_stage_cost"].as_f64().unwrap() < 30.0);
}

#[test]
fn a_state_out_of_control_stops_the_daemon_with_an_error_and_a_summary() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    // A steady push of 2 m/s² on inputs bounded to 1: no input in U holds
    // the robot, which drifts off at 1 m/s² or more and leaves the envelope
    // (safety.max_state = 90) some 13 s in. The tryout at load follows the
    // closed loop for 11 s here (the 1 s horizon, then at least 10 s), when
    // the drift has reached a norm of some 62, inside the margin (81): the
    // regulation is accepted and the run must stop itself. (A far start,
    // which drove this test before, is refused at load: tests/it/tryout.rs.)
    let text = std::fs::read_to_string(repo_file("config/paper.toml")).unwrap();
    let pushed = text
        .replace(
            "kind = \"paper\"        # g = amplitude * (sin(t x1), sin(t x3)) on (x2', x4')\namplitude = 0.5\n",
            "kind = \"constant\"\naccel = [2.0, 0.0]\n",
        )
        .replace(
            "initial_state = [6.0, 2.0, 5.0, -4.0]",
            "initial_state = [0.0, 0.0, 0.0, 0.0]",
        )
        .replace("horizon = 5.0 ", "horizon = 1.0 ")
        .replace(
            "tick = 0.001 ",
            "input_min = [-1.0, -1.0]\ninput_max = [1.0, 1.0]\ntick = 0.001 ",
        )
        + "\n[safety]\nmax_state = 90.0\n";
    assert!(
        pushed.contains("accel = [2.0, 0.0]")
            && pushed.contains("initial_state = [0.0, 0.0, 0.0, 0.0]")
            && pushed.contains("horizon = 1.0 ")
            && pushed.contains("input_max = [1.0, 1.0]"),
        "every edit made"
    );
    let path = std::env::temp_dir().join(format!("rhcd-pushed-{}.toml", std::process::id()));
    std::fs::write(&path, pushed).unwrap();
    let started = std::time::Instant::now();
    let out = rhcd(&[
        "run",
        "--config",
        path.to_str().unwrap(),
        "--duration",
        "30",
        "--log-format",
        "json",
    ]);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        started.elapsed().as_secs_f64() < 25.0,
        "stopped at the trip, not at its duration"
    );
    let s = final_summary(&stderr);
    assert_run!(s, s["last_trip_cause"] == "state_out_of_envelope");
    // Past the 11 s the tryout looked at.
    assert_run!(s, s["t_s"].as_f64().unwrap() > 11.0);
    let verdict = s["verdict"].as_str().unwrap();
    assert_run!(
        s,
        verdict.starts_with("failed: fatal trip state_out_of_envelope")
    );
    assert_eq!(
        s["message"], verdict,
        "the log line starts with the verdict"
    );
    assert_run!(s, s["non_finite_inputs"] == 0);
    assert_run!(s, s["cost"].as_f64().unwrap().is_finite());
    let last = stderr.lines().last().unwrap();
    assert!(
        last.contains("safety trip: state_out_of_envelope"),
        "{last}"
    );
    // `simulate` stops there too, with the same cause and exit 1.
    let out = rhcd(&[
        "simulate",
        "--config",
        path.to_str().unwrap(),
        "--duration",
        "30",
    ]);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("safety trip at t = "), "{stderr}");
    assert!(stderr.contains("state_out_of_envelope"), "{stderr}");
    let _ = std::fs::remove_file(path);
}

#[test]
fn quit_usr2_and_alrm_stop_cleanly_and_usr1_logs_a_summary() {
    // (SIGHUP reloads the config: tests/it/service.rs.)
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    for sig in [libc::SIGQUIT, libc::SIGUSR2, libc::SIGALRM] {
        let mut child = spawn_daemon("config/paper.toml", &[]);
        std::thread::sleep(std::time::Duration::from_millis(500));
        signal(&child, sig);
        let status = wait_with_deadline(&mut child, 1.0).expect("stopped within 1 s");
        let mut stderr = String::new();
        std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
        // They killed the process with no summary before.
        assert_eq!(status.code(), Some(0), "signal {sig}: {stderr}");
        assert!(final_summary(&stderr)["cycles"].as_u64().unwrap() > 300);
    }
    let mut child = spawn_daemon("config/paper.toml", &["--duration", "1.5"]);
    std::thread::sleep(std::time::Duration::from_millis(600));
    signal(&child, libc::SIGUSR1);
    let status = wait_with_deadline(&mut child, 3.0).expect("ran its duration");
    let mut stderr = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    assert_eq!(status.code(), Some(0), "{stderr}");
    let requested: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("\"kind\":\"requested\""))
        .collect();
    assert_eq!(requested.len(), 1, "{stderr}");
    // It went on to its duration and its final summary.
    let s = final_summary(&stderr);
    assert_run!(s, s["elapsed_s"].as_f64().unwrap() > 1.4);
}

/// Each thread of process `pid`: its name and the cores it may run on.
fn thread_cores(pid: u32) -> Vec<(String, String)> {
    let tasks = std::fs::read_dir(format!("/proc/{pid}/task")).unwrap();
    tasks
        .flatten()
        .filter_map(|t| {
            let comm = std::fs::read_to_string(t.path().join("comm")).ok()?;
            let status = std::fs::read_to_string(t.path().join("status")).ok()?;
            let cores = status
                .lines()
                .find(|l| l.starts_with("Cpus_allowed_list:"))?;
            Some((
                comm.trim().to_owned(),
                cores.split_whitespace().nth(1)?.to_owned(),
            ))
        })
        .collect()
}

#[test]
fn only_the_threads_seated_on_the_fast_core_may_run_there() {
    // config/paper.toml: fast loop and plant on core 1, optimizer on core 0.
    // Whatever else the daemon runs (the supervisor, the log writer, the
    // control socket's threads) must stay off core 1: each of their wake-ups
    // there is a timer interrupt beside the fast loop's.
    if std::thread::available_parallelism().map_or(1, |n| n.get()) < 2 {
        eprintln!("one core: nothing to keep off it");
        return;
    }
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let mut child = spawn_daemon("config/paper.toml", &["--duration", "3"]);
    std::thread::sleep(std::time::Duration::from_secs(1));
    let threads = thread_cores(child.id());
    let _ = wait_with_deadline(&mut child, 10.0);
    let seat = |name: &str| {
        threads
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, c)| c.as_str())
    };
    assert_eq!(seat("rhcd-fast"), Some("1"), "{threads:?}");
    assert_eq!(seat("rhcd-plant"), Some("1"), "{threads:?}");
    assert_eq!(seat("rhcd-optimizer"), Some("0"), "{threads:?}");
    let others: Vec<_> = threads
        .iter()
        .filter(|(n, _)| n != "rhcd-fast" && n != "rhcd-plant")
        .collect();
    assert!(others.iter().any(|(n, _)| n == "rhcd"), "{threads:?}");
    for (name, cores) in others {
        let on_core_1 = cores.split(',').any(|r| match r.split_once('-') {
            Some((a, b)) => a.parse::<u32>().unwrap() <= 1 && 1 <= b.parse::<u32>().unwrap(),
            None => r == "1",
        });
        assert!(
            !on_core_1,
            "{name} may run on the fast core ({cores}): {threads:?}"
        );
    }
}
