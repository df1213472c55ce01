//! A robot that sends 50 states a second, as diff_drive_controller's
//! odometry comes, against a fast loop of 200 ticks a second: the protocol
//! page's Python robot (`docs/minimal_robot.py`, written from
//! docs/protocol.md) stepping every 20 ms, beside config/minimal_robot.toml.
//! Declared (`plant.state_rate = 50`), it drives to its set point without a
//! trip and the run is healthy; left undeclared with the default sample age,
//! every gap between two of its states trips the safe state.

use super::minimal::python_robot_stepping;
use super::{finish, free_port, scratch};
use crate::common::{repo_file, spawn_rhcd};
use crate::daemon::RT_LOCK;
use crate::lifecycle::final_summary;

/// config/minimal_robot.toml on `port`, unsigned, without its
/// `max_sample_age` (so that the default applies), and with `plant` extra.
fn config(dir: &std::path::Path, port: u16, plant: &str) -> String {
    let text = std::fs::read_to_string(repo_file("config/minimal_robot.toml")).unwrap();
    let (listen, age, kind) = (
        "listen = \"127.0.0.1:7600\"",
        "max_sample_age = 0.05",
        "kind = \"external\"",
    );
    assert!(text.contains(listen) && text.contains(age) && text.contains(kind));
    let text = text
        .replace(listen, &format!("listen = \"127.0.0.1:{port}\""))
        .replace(age, "")
        .replacen(kind, &format!("{kind}\n{plant}"), 1);
    let path = dir.join(format!("rate-{port}.toml"));
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_owned()
}

/// The daemon for `seconds` and the robot stepping every 20 ms for a
/// second more: the daemon's final summary, the robot's last state and the
/// daemon's log.
fn run(name: &str, plant: &str, seconds: u32) -> (serde_json::Value, Vec<f64>, String) {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch(name);
    let port = free_port();
    let cfg = config(&dir, port, plant);
    let d = spawn_rhcd(&[
        "run",
        "--config",
        &cfg,
        "--duration",
        &seconds.to_string(),
        "--log-format",
        "json",
    ]);
    std::thread::sleep(std::time::Duration::from_millis(300));
    // The page's robot steps, and sends a state, every --tick: 20 ms.
    let robot = python_robot_stepping(port, &(seconds + 1).to_string(), None, "0.02");
    let log = finish(d, 20.0);
    let out = robot.wait_with_output().unwrap();
    let last = String::from_utf8_lossy(&out.stdout)
        .trim()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let _ = std::fs::remove_dir_all(dir);
    (final_summary(&log), last, log)
}

#[test]
fn a_fifty_hertz_robot_declared_as_such_drives_to_its_set_point_healthy() {
    let (s, last, _) = run("rate-50", "state_rate = 50.0", 5);
    // 60 ms of sample age (3 periods): no trip, no stale sample.
    assert_eq!(s["safety_trips"], 0, "{s}");
    assert_eq!(s["link_losses"], 0, "{s}");
    assert_eq!(s["stale_samples"], 0, "{s}");
    assert_eq!(s["verdict"], "healthy", "{s}");
    let rate = s["state_rate_hz"].as_f64().unwrap();
    assert!((45.0..=51.0).contains(&rate), "{s}");
    // From (1, -1), 1.41 m away; where the robot ended (it ran on,
    // unpowered, after the daemon).
    let dist = last[0].hypot(last[2]);
    assert!(
        dist < 0.5,
        "the robot ended at {last:?}, {dist} m from the set point"
    );
}

#[test]
fn a_fifty_hertz_robot_left_undeclared_trips_on_the_default_sample_age_and_is_measured() {
    let (s, _, log) = run("rate-none", "", 3);
    // 10 ms (2 ticks of 5 ms) against 20 ms between states: a trip at
    // nearly every gap (some 100 in 2 s), as the daemon did before the
    // rate could be declared; each trip's tick is a stale sample.
    let trips = s["safety_trips"].as_u64().unwrap();
    assert!(trips >= 20, "{s}");
    assert!(s["stale_samples"].as_u64().unwrap() >= trips, "{s}");
    // What arrived, for the operator to declare.
    let rate = s["state_rate_hz"].as_f64().unwrap();
    assert!((40.0..=51.0).contains(&rate), "{s}");
    let lines: Vec<serde_json::Value> = log
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect();
    let message = |l: &serde_json::Value| l["message"].as_str().unwrap_or("").to_owned();
    // The first trip in full, then at most a line a second with the count
    // of those since: some 150 trips in 3 s, at most 5 lines, every trip
    // counted in one of them.
    let trip_lines: Vec<&serde_json::Value> = lines
        .iter()
        .filter(|l| l["level"] == "ERROR" && message(l).starts_with("safety trip"))
        .collect();
    assert!((2..=5).contains(&trip_lines.len()), "{trip_lines:?}");
    assert_eq!(
        message(trip_lines[0]),
        "safety trip: no fresh plant sample within safety.max_sample_age: holding the last input, then zero, until samples return"
    );
    let told: u64 = trip_lines[1..]
        .iter()
        .map(|l| l["repeated"].as_u64().unwrap())
        .sum();
    assert_eq!(1 + told, trips, "{trip_lines:?}");
    // The repeats measure the rate and name the key that declares it.
    let repeat = message(trip_lines[1]);
    let declared: f64 = repeat
        .split_once("no state rate is declared: set plant.state_rate = ")
        .unwrap_or_else(|| panic!("{repeat}"))
        .1
        .parse()
        .unwrap();
    assert!((40.0..=51.0).contains(&declared), "{repeat}");
    assert!(
        s["verdict"]
            .as_str()
            .unwrap()
            .ends_with(&format!("set plant.state_rate = {}", rate.round())),
        "{s}"
    );
    // A recovery is told as the trip's, with how long the safe state held:
    // from the trip, 2 ticks (10 ms) after a state, to the next state 20 ms
    // after it, and 2 fresh ticks more.
    let recovered: Vec<String> = lines
        .iter()
        .map(message)
        .filter(|m| m.starts_with("safety trip stale_sample recovered"))
        .collect();
    assert!((2..=5).contains(&recovered.len()), "{recovered:?}");
    let after: f64 = recovered[0]
        .strip_prefix("safety trip stale_sample recovered after ")
        .and_then(|r| r.split(" ms: samples fresh again").next())
        .and_then(|ms| ms.parse().ok())
        .unwrap_or_else(|| panic!("{recovered:?}"));
    assert!((10.0..=100.0).contains(&after), "{recovered:?}");
    // Not told as a want of plans.
    assert!(!log.contains("no usable plan"), "{log}");
}
