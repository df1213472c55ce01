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

/// `rhcd solve --format json` of the example's binary on `config` (TOML text).
fn solve_json(name: &str, config: &str) -> serde_json::Value {
    let path = std::env::temp_dir().join(format!("rhcd-quad-{name}-{}.toml", std::process::id()));
    std::fs::write(&path, config).unwrap();
    let out = Command::new(example())
        .args(["solve", "--format", "json", "--config"])
        .arg(&path)
        .output()
        .unwrap();
    let _ = std::fs::remove_file(&path);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The example declares its floor as two constraints, one per rotor, and
/// `rhcd models` lists them. From rest on the floor the plan to (1, 1)
/// keeps both rotors above it at a KKT point (the config's weight, 1e3 per
/// metre, is an exact penalty here); weighed next to nothing (1e-9) the plan
/// tilts a rotor 1.3 cm below it, measured: the constraint is active, not
/// met by chance.
#[test]
fn a_users_declared_constraint_keeps_the_drones_rotors_above_the_floor() {
    let models = Command::new(example()).arg("models").output().unwrap();
    let listing = String::from_utf8_lossy(&models.stdout);
    assert!(
        listing.contains("constraints g(x, u) <= 0: left_rotor_depth (m), right_rotor_depth (m); g_N(x) <= 0: left_rotor_depth (m), right_rotor_depth (m)"),
        "{listing}"
    );
    let text = std::fs::read_to_string(repo_file("examples/planar_quadrotor.toml")).unwrap();
    let kept = solve_json("kept", &text);
    assert_eq!(kept["converged"], true, "{kept}");
    assert!(
        kept["constraint_violation"].as_f64().unwrap() <= 1e-4,
        "{kept}"
    );
    let soft = text
        .replace(
            "constraint_weight = [1e3, 1e3]",
            "constraint_weight = [1e-9, 1e-9]",
        )
        .replace(
            "terminal_constraint_weight = [1e3, 1e3]",
            "terminal_constraint_weight = [1e-9, 1e-9]",
        );
    assert_ne!(soft, text);
    let free = solve_json("free", &soft);
    assert!(
        free["constraint_violation"].as_f64().unwrap() > 5e-3,
        "{free}"
    );
    assert!(free["cost"].as_f64().unwrap() < kept["cost"].as_f64().unwrap());
}

/// The drone's floor against IPOPT on the same OCP
/// (tests/data/peer_nmpc_quadrotor.json, made by `scripts/peer_nmpc.sh`
/// from the OCP's definition, 18 to 20 guesses each, the floor active in
/// every case): each cold solve, from the case's state to its set point,
/// converges at IPOPT's best within 0.5 % with both rotors above the floor
/// within the KKT tolerance.
#[test]
fn the_drones_cold_solves_above_the_floor_reach_ipopts_best() {
    let data: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(repo_file("tests/data/peer_nmpc_quadrotor.json")).unwrap(),
    )
    .unwrap();
    let text = std::fs::read_to_string(repo_file("examples/planar_quadrotor.toml")).unwrap();
    let cases = data["cases"].as_array().unwrap();
    assert!(cases.len() >= 8);
    let mut misses = Vec::new();
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let best = case["best_cost"].as_f64().unwrap();
        let x0: Vec<f64> = serde_json::from_value(case["initial_state"].clone()).unwrap();
        let r: Vec<f64> = serde_json::from_value(case["setpoint"].clone()).unwrap();
        let config = text
            .replace(
                "initial_state = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
                &format!("initial_state = {x0:?}"),
            )
            .replace(
                "waypoints = [[1.0, 1.0], [-1.0, 0.5]]",
                &format!("waypoints = [{r:?}]"),
            );
        let s = solve_json(name, &config);
        let (cost, violation) = (
            s["cost"].as_f64().unwrap(),
            s["constraint_violation"].as_f64().unwrap(),
        );
        eprintln!(
            "{name}: {cost:.6} / {best:.6} = {:.6}, {} iterations, {} µs, violation {violation:.1e}",
            cost / best,
            s["iterations"],
            s["solve_time_us"]
        );
        if s["converged"] != true || (cost - best).abs() > 0.005 * best || violation > 1e-4 {
            misses.push(format!("{name}: {s}"));
        }
    }
    assert!(misses.is_empty(), "{}", misses.join("\n"));
}
