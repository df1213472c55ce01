//! Whether a run worked, as a user reads it: `simulate`'s tracking errors
//! against the ones its CSV gives, the daemon's verdict on a clean run, a
//! faulty one and a fatal one (in `lifecycle`), `ctl` commands in the log and
//! the set point in `stats`, and docs/daemon.md's summary table against the fields.

use crate::common::*;
use crate::daemon::RT_LOCK;
use crate::lifecycle::wait_with_deadline;
use crate::run_assert::assert_run;
use crate::service::{Client, H, STATS_LAG, setup, spawn, stderr_of};
use rhcd::rt::{self, RunOptions, Summary, Verdict};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// `rhcd simulate --config CONFIG --out CSV`: its stdout and the CSV's
/// header and rows.
fn simulate_with_csv(config: &str) -> (String, Vec<String>, Vec<Vec<f64>>) {
    let out_path = std::env::temp_dir().join(format!(
        "rhcd-verdict-{}-{}.csv",
        std::process::id(),
        config.replace('/', "-")
    ));
    let out = rhcd(&[
        "simulate",
        "--config",
        repo_file(config).to_str().unwrap(),
        "--out",
        out_path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{out:?}");
    let text = std::fs::read_to_string(&out_path).unwrap();
    let _ = std::fs::remove_file(&out_path);
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (String::from_utf8(out.stdout).unwrap(), header, rows)
}

/// The error at the end of each dwell, from the CSV alone: (set point, t of
/// the dwell's last row, |(x1, x3) − (r_x, r_y)| there).
fn dwell_ends(header: &[String], rows: &[Vec<f64>]) -> Vec<([f64; 2], f64, f64)> {
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (t, x1, x3, rx, ry) = (col("t"), col("x1"), col("x3"), col("r_x"), col("r_y"));
    let mut ends = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        let r = [row[rx], row[ry]];
        let next = rows.get(i + 1).map(|n| [n[rx], n[ry]]);
        if next != Some(r) {
            ends.push((r, row[t], (row[x1] - r[0]).hypot(row[x3] - r[1])));
        }
    }
    ends
}

/// The number after `key` in `line` (up to a space).
fn number_after(line: &str, key: &str) -> f64 {
    let rest = &line[line.find(key).unwrap_or_else(|| panic!("{key} in {line}")) + key.len()..];
    rest.split(' ').next().unwrap().parse().unwrap()
}

#[test]
fn simulate_prints_the_final_error_the_csv_gives() {
    // Whole simulations in a child process: not beside a timed daemon test.
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (stdout, header, rows) = simulate_with_csv("config/paper.toml");
    assert!(
        stdout.contains("regulated point: CSV columns x1, x3 (set point: r_x, r_y)"),
        "{stdout}"
    );
    assert!(header.iter().any(|h| h == "x1") && header.iter().any(|h| h == "x3"));
    let ends = dwell_ends(&header, &rows);
    assert_eq!(ends.len(), 1, "one set point held");
    let line = stdout
        .lines()
        .find(|l| l.starts_with("set point (0, 0): final error "))
        .unwrap_or_else(|| panic!("{stdout}"));
    let printed = number_after(line, "final error ");
    assert!(
        (printed - ends[0].2).abs() < 1e-6,
        "{printed} vs {:?}",
        ends[0]
    );
    assert!(line.ends_with(" m"), "{line}");
}

#[test]
fn simulate_prints_the_error_at_the_end_of_each_dwell() {
    // Whole simulations in a child process: not beside a timed daemon test.
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    // The unicycle's record: its controller state is the output point, and
    // the plant's own columns follow; four waypoints, 4 s each, over 20 s.
    let (stdout, header, rows) = simulate_with_csv("config/soak.toml");
    let ends = dwell_ends(&header, &rows);
    assert_eq!(ends.len(), 5, "{ends:?}");
    let printed: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("set point ("))
        .collect();
    assert_eq!(printed.len(), ends.len(), "{stdout}");
    for (line, (r, t, error)) in printed.iter().zip(&ends) {
        assert!(
            line.starts_with(&format!("set point ({}, {})", r[0], r[1])),
            "{line} for {r:?}"
        );
        let key = if line.contains("final error ") {
            "final error "
        } else {
            assert!(
                (number_after(line, "until t = ") - t).abs() < 1e-3,
                "{line}"
            );
            "error "
        };
        let e = number_after(line, key);
        assert!((e - error).abs() < 1e-6, "{line}: {error} from the CSV");
    }
    assert!(printed.last().unwrap().contains("final error "), "{stdout}");
}

/// The daemon on `cfg` for `seconds`, in-process, its final summary.
fn run_daemon(cfg: &rhcd::config::Config, seconds: f64) -> Summary {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let opts = RunOptions {
        duration: Some(seconds),
        ..Default::default()
    };
    rt::run(cfg, &opts, Arc::new(AtomicBool::new(false))).unwrap()
}

#[test]
fn a_sensor_that_dies_for_good_is_told_as_the_safe_state_not_a_recovery() {
    // Every sample from t = 1 s on is lost: the final summary is taken
    // while the stale-sample trip holds (it read "1 safety trips recovered").
    let cfg = paper_plus("[faults]\nsensor_dropout_rate = 1.0\nstart = 1.0");
    let s = run_daemon(&cfg, 2.5);
    assert_run!(
        s,
        s.last_trip == Some(rhcd::control::TripCause::StaleSample)
    );
    let verdict = s.verdict().to_string();
    // The trip comes safety.max_sample_age (10 ticks of 1 ms) after the
    // last sample, at t = 1.01 s (later by the periods a busy machine
    // skips): before the run ends, whatever the load.
    assert!(verdict.starts_with("degraded: "), "{verdict}");
    let since = verdict
        .split_once("in the safe state since t = ")
        .and_then(|(_, v)| v.split(" s (stale_sample)").next())
        .and_then(|t| t.parse::<f64>().ok())
        .unwrap_or_else(|| panic!("{verdict}"));
    assert!((1.0..2.0).contains(&since), "{verdict}");
    assert!(!verdict.contains("recovered"), "{verdict}");
}

#[test]
fn a_short_clean_run_is_healthy() {
    // A 5 ms tick, so that half a tick leaves room for a shared machine's
    // wake-up latency.
    let cfg = paper_edited("tick = 0.001 ", "tick = 0.005 ");
    let s = run_daemon(&cfg, 4.0);
    assert_run!(s, s.cycles > 600);
    assert_eq!(s.tick_period_us, 5000.0);
    assert_run!(s, s.verdict() == Verdict::Healthy);
    assert!(
        s.status_line().starts_with("healthy cycles="),
        "{}",
        s.status_line()
    );
}

#[test]
fn a_solver_slower_than_h_degrades_the_run() {
    // Every solve in [0.5, 2.5) s takes 0.6 s > h = 0.5 s: deadline misses.
    let cfg = paper_plus("[faults]\nsolver_delay_ms = 600\nstart = 0.5\nstop = 2.5");
    let s = run_daemon(&cfg, 4.0);
    assert_run!(s, s.deadline_misses >= 2);
    match s.verdict() {
        Verdict::Degraded(why) => {
            assert!(
                why.iter().any(|w| w.starts_with("deadline misses")),
                "{why:?}"
            )
        }
        v => panic!("{v} for {s:?}"),
    }
}

#[test]
fn ctl_commands_are_logged_and_stats_carries_the_set_point_in_force() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, socket, config) = setup("ctl-verdict");
    let mut child = spawn(&config, 4.0, None);
    let mut c = Client::connect(&socket);
    std::thread::sleep(std::time::Duration::from_millis(700));
    let stats = c.send(r#"{"cmd":"stats"}"#);
    assert_eq!(stats["stats"]["r_x"], 0.5, "{stats}");
    assert_eq!(stats["stats"]["r_y"], 0.0, "{stats}");
    assert!(stats["stats"]["verdict"].is_string(), "{stats}");
    let r = c.send(r#"{"cmd":"setpoint","point":[1.0,-1.0]}"#);
    assert_eq!(r["ok"], true, "{r}");
    let r = c.send(r#"{"cmd":"setpoint","point":[20000,0]}"#);
    assert_eq!(r["ok"], false, "{r}");
    // Followed from a boundary at most two intervals on.
    std::thread::sleep(std::time::Duration::from_secs_f64(
        2.0 * H + 5.0 * STATS_LAG,
    ));
    let stats = c.send(r#"{"cmd":"stats"}"#);
    assert_eq!(stats["stats"]["r_x"], 1.0, "{stats}");
    assert_eq!(stats["stats"]["r_y"], -1.0, "{stats}");
    let status = wait_with_deadline(&mut child, 10.0).expect("ran its duration");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(0), "{stderr}");
    let lines_with = |what: &str| stderr.lines().filter(|l| l.contains(what)).count();
    assert_eq!(lines_with("ctl setpoint (1, -1): accepted"), 1, "{stderr}");
    let refused: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("ctl setpoint (20000, 0): refused: "))
        .collect();
    assert_eq!(refused.len(), 1, "{stderr}");
    assert!(refused[0].contains("\"WARN\""), "{}", refused[0]);
    assert_eq!(lines_with("ctl stats"), 0, "stats is not logged");
    let _ = std::fs::remove_dir_all(dir);
}

/// The first cells of docs/daemon.md's summary table (the one headed
/// `| field | group |`), the table the README points to.
fn documented_summary_fields() -> Vec<String> {
    let page = std::fs::read_to_string(repo_file("docs/daemon.md")).unwrap();
    let mut lines = page
        .lines()
        .skip_while(|l| !l.starts_with("| field | group |"))
        .skip(2);
    let mut fields = Vec::new();
    for line in lines.by_ref().take_while(|l| l.starts_with('|')) {
        let cell = line.split('|').nth(1).unwrap().trim();
        fields.push(cell.trim_matches('`').to_string());
    }
    fields
}

#[test]
fn the_daemon_page_documents_every_summary_field_and_no_other() {
    let json = serde_json::to_value(Summary::default()).unwrap();
    let mut serialized: Vec<String> = json.as_object().unwrap().keys().cloned().collect();
    serialized.sort();
    let mut documented = documented_summary_fields();
    assert!(!documented.is_empty(), "no summary table in docs/daemon.md");
    let rows = documented.len();
    documented.sort();
    documented.dedup();
    assert_eq!(documented.len(), rows, "a field documented twice");
    let missing: Vec<_> = serialized
        .iter()
        .filter(|f| !documented.contains(f))
        .collect();
    let extra: Vec<_> = documented
        .iter()
        .filter(|f| !serialized.contains(f))
        .collect();
    assert!(
        missing.is_empty(),
        "not in docs/daemon.md's table: {missing:?}"
    );
    assert!(
        extra.is_empty(),
        "in docs/daemon.md's table, not a field: {extra:?}"
    );
}
