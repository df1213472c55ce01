//! A robot that is not where its `[plant.robot]` says it starts: the
//! daemon's config passed its tryout from the declared start, so the way
//! from the robot's real first state is tried when that state arrives,
//! before any input is sent.

use super::{column, csv, external_config, finish, free_port, robot, scratch};
use crate::common::spawn_rhcd;
use crate::daemon::RT_LOCK;

#[test]
fn a_robot_whose_first_state_is_2_km_out_is_refused_before_any_input() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("far-start");
    let port = free_port();
    // The daemon's config declares the robot at the origin, as shipped.
    let config = external_config(&dir, port, "", "");
    let declared = std::fs::read_to_string(&config).unwrap();
    let start = "initial_state = [0.0, 0.0, 0.0, 0.0]";
    assert!(declared.contains(start), "{declared}");
    // The robot (`rhcd plant`) starts 2 km out.
    let far = dir.join("far-robot.toml");
    std::fs::write(
        &far,
        declared.replace(start, "initial_state = [2000.0, 0.0, 0.0, 0.0]"),
    )
    .unwrap();
    let c = config.to_str().unwrap();
    let d = spawn_rhcd(&["run", "--config", c, "--duration", "10"]);
    std::thread::sleep(std::time::Duration::from_millis(300));
    let record = dir.join("robot.csv");
    let r = robot(&far, "4", &record);
    let started = std::time::Instant::now();
    let mut d = d;
    let status = crate::lifecycle::wait_with_deadline(&mut d, 8.0).expect("the daemon ended");
    let out = finish(d, 1.0);
    assert!(started.elapsed().as_secs_f64() < 6.0, "{out}");
    assert_eq!(status.code(), Some(1), "{out}");
    // Refused for its trial solve or, where the cold solve gets further in
    // its time (a quiet machine against one beside stress-ng), for the
    // closed loop it predicts: either is one line, and no input is sent.
    let refused =
        "is refused, no input was sent: from it to reference.waypoints[0] = [2.0, 0.0], the ";
    assert!(
        out.contains("the robot's first state [1999.")
            && (out.contains(&format!("{refused}trial "))
                || out.contains(&format!("{refused}predicted closed loop "))),
        "{out}"
    );
    finish(r, 10.0);
    // The robot took no input: its force and torque stayed zero throughout.
    let (header, rows) = csv(&record);
    let inputs = [column(&header, "F"), column(&header, "tau")];
    assert!(!rows.is_empty(), "{header:?}");
    for row in &rows {
        for i in inputs {
            assert_eq!(row[i], 0.0, "{header:?} {row:?}");
        }
    }
    let _ = std::fs::remove_dir_all(dir);
}
