//! A model that is none of the built-ins, brought by a program of its own:
//! examples/planar_quadrotor.rs, built by `cargo test` with the other
//! examples, runs rhcd's command line with its model registered.

use crate::common::repo_file;
use std::path::PathBuf;
use std::process::Command;

/// The example's binary, beside this test binary's directory.
fn example() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().unwrap().parent().unwrap();
    dir.join("examples").join("planar_quadrotor")
}

#[test]
fn a_users_own_model_flies_to_its_waypoints_through_rhcds_commands() {
    let _lock = crate::daemon::RT_LOCK.lock();
    let dir = std::env::temp_dir().join(format!("rhcd-quadrotor-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("quad.csv");
    let config = repo_file("examples/planar_quadrotor.toml");
    let out = Command::new(example())
        .args(["simulate", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(&csv)
        .output()
        .expect("the example is built with the tests");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The record names the model's own states and inputs.
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.starts_with("t,x,y,phi,vx,vy,omega,thrust_left,thrust_right,"),
        "{header}"
    );
    // At the end of each 4 s dwell the drone is near its waypoint, (1, 1)
    // then (-1, 0.5), through gusts and a body harder to turn than the model.
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    for (t, (px, py)) in [(3.9, (1.0, 1.0)), (7.9, (-1.0, 0.5))] {
        let row = rows
            .iter()
            .find(|r| (r[0] - t).abs() < 5e-4)
            .expect("a row at that time");
        let miss = ((row[1] - px).powi(2) + (row[2] - py).powi(2)).sqrt();
        assert!(
            miss < 0.1,
            "at t = {t} s the drone is {miss} m from ({px}, {py})"
        );
    }
    // `figures`, `run` (the daemon, in real time), `solve` and `models`
    // know it too.
    let figures = Command::new(example())
        .args(["figures", "--duration", "2", "--config"])
        .arg(&config)
        .arg("--out-dir")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        figures.status.success(),
        "{}",
        String::from_utf8_lossy(&figures.stderr)
    );
    for name in [
        "fig2_x",
        "fig3_y",
        "fig4_phi",
        "fig5_vx",
        "fig6_vy",
        "fig7_omega",
    ] {
        assert!(dir.join(format!("{name}.svg")).exists(), "{name}");
    }
    let run = Command::new(example())
        .args(["run", "--duration", "1", "--log-format", "json", "--config"])
        .arg(&config)
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{log}");
    assert!(log.contains("\"deadline_misses\":0"), "{log}");
    let solve = Command::new(example())
        .args(["solve", "--config"])
        .arg(&config)
        .output()
        .unwrap();
    assert!(
        solve.status.success(),
        "{}",
        String::from_utf8_lossy(&solve.stderr)
    );
    let models = Command::new(example()).arg("models").output().unwrap();
    let listing = String::from_utf8_lossy(&models.stdout);
    assert!(
        listing.contains("planar_quadrotor: a drone in the vertical plane"),
        "{listing}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
