//! Losses on the link: a robot killed under control (the daemon trips to
//! its safe state and adopts the next robot) and a daemon killed under
//! control (the robot zeroes its actuators within the input's timeout).

use super::{column, csv, daemon_then_robot, finish, output_point, robot, scratch};
use crate::daemon::RT_LOCK;
use crate::lifecycle::{final_summary, signal};

#[test]
fn a_killed_robot_trips_the_safe_state_and_a_new_one_is_adopted() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("kill-robot");
    let (config, d, first) = daemon_then_robot(&dir, "12", "30", "first");
    std::thread::sleep(std::time::Duration::from_secs(3));
    signal(&first, libc::SIGKILL);
    finish(first, 5.0);
    std::thread::sleep(std::time::Duration::from_secs(2));
    let second = robot(&config, "30", &dir.join("second.csv"));
    let out = finish(d, 25.0);
    signal(&second, libc::SIGTERM);
    finish(second, 5.0);
    let s = final_summary(&out);
    assert_eq!(s["link_losses"], 1, "{s}");
    assert_eq!(s["safety_trips"], 1, "{s}");
    assert_eq!(s["last_trip_cause"], "stale_sample", "{s}");
    assert_eq!(s["non_finite_inputs"], 0, "{s}");

    // The daemon's record: the robot's state stops changing at its death;
    // the applied input is zero (STOP) from the trip on.
    let (_, rows) = csv(&dir.join("daemon.csv"));
    let dt = 0.001;
    // From 1 s on (the robot was killed at about 3 s): the first tick whose
    // state is the previous tick's and still the same 50 ticks later.
    let frozen_from = (1..rows.len() - 50)
        .find(|&i| {
            rows[i][0] > 1.0
                && rows[i][1..6] == rows[i - 1][1..6]
                && rows[i][1..6] == rows[i + 50][1..6]
        })
        .expect("the state froze");
    let last_new = rows[frozen_from - 1][0];
    let trip_row = frozen_from
        + rows[frozen_from..]
            .iter()
            .position(|r| r[6] == 0.0 && r[7] == 0.0)
            .expect("zero input after the loss");
    let trip = rows[trip_row][0];
    // max_sample_age = 0.01 s: the trip comes on the 11th tick without a
    // state. Ticks the fast loop ran, one row each: a loaded machine may
    // skip periods in between, which stretch the wall time, not the count.
    let ticks_without = trip_row - (frozen_from - 1);
    assert!(
        ticks_without <= 12,
        "last state at {last_new}, trip at {trip}: {ticks_without} ticks"
    );
    assert!(
        trip - last_new >= 0.010 - 1e-9 - dt,
        "tripped before the sample age: last state at {last_new}, trip at {trip}"
    );
    assert!(rows.iter().all(|r| r[6].is_finite() && r[7].is_finite()));

    // The second robot: STOP first, then control again, and it tracks the
    // set point of [8, 12) s, (0, 2), by the end.
    let (header, rows) = csv(&dir.join("second.csv"));
    let stop = column(&header, "stop");
    assert!(
        rows.iter().take(20).any(|r| r[stop] == 1.0),
        "STOP sent to the new robot"
    );
    let resumed = rows.iter().position(|r| r[stop] == 0.0 && r[6] != 0.0);
    assert!(resumed.is_some(), "control resumed");
    let (_, rows) = csv(&dir.join("daemon.csv"));
    let (px, py) = output_point(rows.last().unwrap());
    let err = (px.powi(2) + (py - 2.0).powi(2)).sqrt();
    assert!(err < 0.3, "output point at ({px}, {py}) at the end");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_killed_daemon_leaves_the_robot_with_zero_inputs_within_its_timeout() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("kill-daemon");
    let (_, d, r) = daemon_then_robot(&dir, "30", "5", "robot");
    std::thread::sleep(std::time::Duration::from_secs(3));
    signal(&d, libc::SIGKILL);
    finish(d, 5.0);
    finish(r, 10.0);
    let (header, rows) = csv(&dir.join("robot.csv"));
    let (f, tau, age) = (
        column(&header, "F"),
        column(&header, "tau"),
        column(&header, "input_age"),
    );
    // The last row at which an input had just arrived (age under a tick).
    let last = rows
        .iter()
        .rposition(|r| r[age] < 0.001)
        .expect("inputs arrived");
    assert!(
        rows[last][f] != 0.0 || rows[last][tau] != 0.0,
        "it was being driven"
    );
    let zero = rows[last..]
        .iter()
        .find(|r| r[f] == 0.0 && r[tau] == 0.0)
        .expect("zeroed after the daemon died");
    let timeout = 0.02; // config/external.toml's link.timeout
    assert!(
        zero[0] - rows[last][0] <= timeout + 0.002 + 1e-9,
        "last input at {}, zero at {}",
        rows[last][0],
        zero[0]
    );
    // And zero from then on.
    let z = rows.iter().position(|r| std::ptr::eq(r, zero)).unwrap();
    assert!(rows[z..].iter().all(|r| r[f] == 0.0 && r[tau] == 0.0));
    let _ = std::fs::remove_dir_all(dir);
}
