//! Every reference is tried in full before it is accepted: each waypoint of
//! a schedule, while paused too, against the envelope along the closed loop
//! the robot would follow (`rhcd::control::tryout`); the config's own
//! waypoints at load. On config/soak.toml a set point 5 km away is inside
//! the envelope (10 000 less its margin) and its plan converges, but the
//! unicycle, driven through its feedback linearization at the 1 ms tick,
//! turns unstable past a few hundred m/s and leaves the envelope (a run
//! that accepted it ended on `state_out_of_envelope` 0.7 s later).

use crate::common::*;
use crate::daemon::RT_LOCK;
use crate::lifecycle::{final_summary, wait_with_deadline};
use crate::service::{Client, stderr_of};
use std::path::Path;
use std::time::Duration;

/// config/soak.toml, its control socket at `socket`, its waypoints
/// replaced by `waypoints` when given.
fn soak_text(socket: &Path, waypoints: Option<&str>) -> String {
    let text = std::fs::read_to_string(repo_file("config/soak.toml")).unwrap();
    let (old_socket, old_points) = (
        "control_socket = \"rhcd.sock\"",
        "waypoints = [[2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [0.0, 0.0]]",
    );
    assert!(text.contains(old_socket) && text.contains(old_points));
    let text = text.replace(
        old_socket,
        &format!("control_socket = \"{}\"", socket.display()),
    );
    match waypoints {
        Some(w) => text.replace(old_points, &format!("waypoints = {w}")),
        None => text,
    }
}

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("rhcd-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_set_point_reached_only_by_leaving_the_envelope_is_refused_in_every_form() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let d = dir("tryout");
    let (socket, config) = (d.join("ctl.sock"), d.join("soak.toml"));
    std::fs::write(&config, soak_text(&socket, None)).unwrap();
    let c_path = config.to_str().unwrap();
    let mut child = spawn_rhcd(&[
        "run",
        "--config",
        c_path,
        "--duration",
        "8",
        "--log-format",
        "json",
    ]);
    let mut c = Client::connect(&socket);
    std::thread::sleep(Duration::from_millis(1500));
    let refused = |r: serde_json::Value, at: &str| {
        assert_eq!(r["ok"], false, "{r}");
        let e = r["error"].as_str().unwrap();
        assert!(e.starts_with(at), "{e}");
        assert!(
            e.contains("the predicted closed loop") && e.ends_with("the reference in force stays"),
            "{e}"
        );
    };
    refused(
        c.send(r#"{"cmd":"setpoint","point":[5000.0,0.0]}"#),
        "point = [5000, 0]: ",
    );
    // Its first point is within reach; its second is tried from rest at it.
    refused(
        c.send(r#"{"cmd":"waypoints","waypoints":[[0.5,0.0],[5000.0,0.0]],"dwell":2.0}"#),
        "waypoints[1] = [5000, 0]: ",
    );
    // While paused nothing is solved for a set point, but it is tried.
    assert_eq!(c.send(r#"{"cmd":"pause"}"#)["ok"], true);
    refused(
        c.send(r#"{"cmd":"setpoint","point":[5000.0,0.0]}"#),
        "point = [5000, 0]: ",
    );
    let r = c.send(r#"{"cmd":"setpoint","point":[1.0,-1.0]}"#);
    assert_eq!(r, serde_json::json!({"ok": true}));
    assert_eq!(c.send(r#"{"cmd":"resume"}"#)["ok"], true);
    let status = wait_with_deadline(&mut child, 15.0).expect("ran its duration");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(0), "{stderr}");
    let s = final_summary(&stderr);
    assert_eq!(s["safety_trips"], 0, "{s}");
    assert_eq!(
        (s["r_x"].as_f64(), s["r_y"].as_f64()),
        (Some(1.0), Some(-1.0)),
        "{s}"
    );
    let _ = std::fs::remove_dir_all(d);
}

/// `simulate` and a 1 s `run` of `c_path` both exit 78 at load, their
/// stderr holding every one of `needles`.
fn refused_at_load(c_path: &str, needles: &[&str]) {
    for args in [
        &["simulate", "--config", c_path][..],
        &["run", "--config", c_path, "--duration", "1"][..],
    ] {
        let out = rhcd(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(78), "{args:?}: {stderr}");
        assert!(
            needles.iter().all(|n| stderr.contains(n)),
            "{args:?}: {stderr}"
        );
    }
}

#[test]
fn a_config_waypoint_reached_only_by_leaving_the_envelope_is_refused_at_load() {
    let d = dir("tryout-load");
    let config = d.join("soak.toml");
    let far = "[[2.0, 0.0], [2000.0, 0.0], [0.0, 2.0], [0.0, 0.0]]";
    std::fs::write(&config, soak_text(&d.join("ctl.sock"), Some(far))).unwrap();
    let c_path = config.to_str().unwrap();
    refused_at_load(
        c_path,
        &[
            "reference.waypoints[1]",
            "[2000.0, 0.0]",
            "the predicted closed loop",
        ],
    );
    // The shipped schedule passes.
    std::fs::write(&config, soak_text(&d.join("ctl.sock"), None)).unwrap();
    let out = rhcd(&["simulate", "--config", c_path, "--duration", "1"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn a_far_start_regulated_to_the_origin_is_refused_at_load_naming_the_start() {
    // config/soak.toml without its waypoints, from 2 km away: the way to
    // the origin is as far as a waypoint 2 km off (a run that was given it
    // ended on `state_out_of_envelope` about 1 s in).
    let d = dir("tryout-start");
    let config = d.join("far.toml");
    let shipped = soak_text(&d.join("ctl.sock"), None);
    let far = shipped
        .replace(
            "waypoints = [[2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [0.0, 0.0]]\ndwell = 4.0\n",
            "",
        )
        .replace(
            "initial_state = [0.0, 0.0, 0.0, 0.0]",
            "initial_state = [2000.0, 0.0, 0.0, 0.0]",
        );
    assert!(!far.contains("dwell = ") && far.contains("[2000.0, 0.0, 0.0, 0.0]"));
    std::fs::write(&config, &far).unwrap();
    let c_path = config.to_str().unwrap();
    refused_at_load(
        c_path,
        &[
            "plant.initial_state = [2000.0, 0.0, 0.0, 0.0]: ",
            "regulated to the origin",
            "the predicted closed loop",
        ],
    );
    // With its waypoints kept, the first leg is refused: the line names the
    // waypoint and the start it is reached from, since either may be wrong.
    std::fs::write(
        &config,
        shipped.replace(
            "initial_state = [0.0, 0.0, 0.0, 0.0]",
            "initial_state = [2000.0, 0.0, 0.0, 0.0]",
        ),
    )
    .unwrap();
    refused_at_load(
        c_path,
        &[
            "reference.waypoints[0] = [2.0, 0.0]: the way to it from plant.initial_state = [2000.0, 0.0, 0.0, 0.0]: ",
        ],
    );
    // An external robot's start is the one its [plant.robot] declares.
    let text = std::fs::read_to_string(repo_file("config/external.toml")).unwrap();
    let external = text
        .replace(
            "waypoints = [[2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [0.0, 0.0]]\ndwell = 4.0\n",
            "",
        )
        .replace(
            "initial_state = [0.0, 0.0, 0.0, 0.0]",
            "initial_state = [2000.0, 0.0, 0.0, 0.0]",
        );
    assert!(!external.contains("dwell = ") && external.contains("[2000.0, 0.0, 0.0, 0.0]"));
    std::fs::write(&config, &external).unwrap();
    let out = rhcd(&["run", "--config", c_path, "--duration", "1"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(78), "{stderr}");
    assert!(
        stderr.contains("plant.robot.initial_state = [2000.0, 0.0, 0.0, 0.0]: "),
        "{stderr}"
    );
    // 20 m away, the same regulation is accepted and ends near the origin.
    std::fs::write(
        &config,
        far.replace("[2000.0, 0.0, 0.0, 0.0]", "[20.0, 0.0, 0.0, 0.0]"),
    )
    .unwrap();
    let out = rhcd(&["simulate", "--config", c_path, "--duration", "20"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn each_command_tries_the_configs_reference_once() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let d = dir("tryout-once");
    // The tryout's debug line, counted: before, `simulate` of a bounded
    // config tried it twice (its run and the unbounded comparison),
    // `figures` four times (one a strategy) and `run` twice (the check
    // before the start and the daemon's own build).
    let tries = |args: &[&str]| {
        let out = rhcd_command()
            .env("RUST_LOG", "rhcd::assemble=debug")
            .args(args)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{args:?}: {stderr}");
        stderr.matches("the config's reference tried").count()
    };
    let constrained = repo_file("config/unicycle-constrained.toml");
    let paper = repo_file("config/paper.toml");
    let (constrained, paper) = (constrained.to_str().unwrap(), paper.to_str().unwrap());
    let figures = d.join("figures");
    for args in [
        &["simulate", "--config", constrained, "--duration", "1"][..],
        &[
            "figures",
            "--config",
            paper,
            "--duration",
            "1",
            "--out-dir",
            figures.to_str().unwrap(),
        ][..],
        &["run", "--config", paper, "--duration", "0.5"][..],
        &["solve", "--config", paper][..],
    ] {
        assert_eq!(tries(args), 1, "{args:?}");
    }
    let _ = std::fs::remove_dir_all(d);
}
