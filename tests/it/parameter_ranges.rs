//! A named model's parameters are held to the ranges its description
//! declares, and a run that never gets a plan says so in its exit status:
//! the values a hostile or mistyped config gave that passed every sign
//! check (a cart of 1e-300 kg, gravity of 1e308 m/s², a point 1e308 m
//! ahead of the axle) and ran into a non-finite state, or failed every solve
//! and exited 0.

use crate::common::{load, repo_file, rhcd};
use rhcd::config::ModelKind;
use rhcd::control::OptimizerError;
use rhcd::ocp::SolveError;
use rhcd::sim::{self, SimOptions};

/// The shipped config `name` with `line` added right after the first
/// `anchor`, in a scratch file.
fn edited(name: &str, anchor: &str, line: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(repo_file(&format!("config/{name}.toml"))).unwrap();
    assert!(text.contains(anchor), "{name} has no {anchor:?}");
    let text = text.replacen(anchor, &format!("{anchor}\n{line}"), 1);
    let dir = std::env::temp_dir().join(format!("rhcd-ranges-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let slug: String = line.chars().filter(char::is_ascii_alphanumeric).collect();
    let path = dir.join(format!("{name}-{slug}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn parameters_outside_their_declared_range_are_refused_naming_the_key_and_the_range() {
    let cases = [
        (
            edited("cartpole", "[model]", "cart_mass = 1e-300"),
            "model.cart_mass = 1.00000e-300: must be between 0.01 and 1000 kg (the mass M of the cart of the cartpole model)",
        ),
        (
            edited("cartpole", "[plant]", "gravity = 1e308"),
            "plant.gravity = 1.00000e308: must be between 0.1 and 100 m/s^2 (the gravitational acceleration g of the cartpole model)",
        ),
        (
            edited("kinematic_unicycle", "[model]", "la = 1e308"),
            "model.la = 1.00000e308: must be between 0.01 and 10 m (the distance of the regulated point ahead of the axle of the kinematic_unicycle model)",
        ),
    ];
    for (config, said) in &cases {
        for command in ["simulate", "solve"] {
            let out = rhcd(&[command, "--config", config.to_str().unwrap()]);
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(78), "{command}: {stderr}");
            assert_eq!(stderr, format!("rhcd: config error: {said}\n"), "{command}");
            assert!(out.stdout.is_empty(), "{command}");
        }
    }
    // The ends of a range are in it.
    let config = edited("kinematic_unicycle", "[model]", "la = 10.0");
    let out = rhcd(&["solve", "--config", config.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// With a point 1e308 m ahead of the axle (what a model declaring a wide
/// range of its own lets through: set here past validation), every solve
/// fails; the run's report says so, with the solver's reason.
#[test]
fn a_simulation_whose_every_solve_fails_reports_it_with_the_reason() {
    let mut cfg = load("config/kinematic_unicycle.toml");
    let ModelKind::Named(ns) = &mut cfg.model else {
        unreachable!("a named model")
    };
    ns.model[0] = 1e308;
    // Its waypoints are refused at load: their trial solve fails too.
    let refused = sim::run(&cfg, &SimOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        refused.starts_with("reference.waypoints[0] = [1.0, 1.0]: ")
            && refused.contains("Q_uu is not positive definite at grid step 0"),
        "{refused}"
    );
    // Regulated to the origin instead, it is refused at load just the same:
    // the way from the start to the origin is tried like a waypoint.
    cfg.reference = Default::default();
    let refused = sim::run(&cfg, &SimOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        refused.contains("Q_uu is not positive definite at grid step 0"),
        "{refused}"
    );
    // With the tryout skipped (as by a caller that tried the reference
    // itself), the run goes on and every one of its solves fails.
    let tried = SimOptions {
        reference_tried: true,
        ..SimOptions::default()
    };
    let run = sim::run(&cfg, &tried).unwrap();
    assert!(run.every_solve_failed());
    assert_eq!(run.stats.adoptions, 0);
    // Every interval of the 12 s run at h = 0.1 s asked for a plan.
    assert_eq!(run.solver_failures(), 120);
    assert_eq!(
        run.last_failure,
        Some(OptimizerError::Solve(SolveError::NotPositiveDefinite {
            step: 0
        }))
    );
    // The shipped la does not.
    let run = sim::run(
        &load("config/kinematic_unicycle.toml"),
        &SimOptions::default(),
    )
    .unwrap();
    assert!(!run.every_solve_failed());
}

/// A daemon whose every solve fails (injected: `faults.failure_rate = 1`)
/// controls on the terminal law alone; it exits 1 naming that, and its
/// verdict is failed.
#[test]
fn a_daemon_run_whose_every_solve_fails_exits_1() {
    let _lock = crate::daemon::RT_LOCK.lock();
    let text = std::fs::read_to_string(repo_file("config/paper.toml")).unwrap();
    let dir = std::env::temp_dir().join(format!("rhcd-ranges-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("every-solve-fails.toml");
    std::fs::write(&config, format!("{text}\n[faults]\nfailure_rate = 1.0\n")).unwrap();
    let out = rhcd(&[
        "run",
        "--config",
        config.to_str().unwrap(),
        "--duration",
        "1.5",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let last = stderr.lines().last().unwrap();
    assert!(
        last.starts_with("rhcd: every solve failed: ")
            && last.contains(" failures, no plan for any of the "),
        "{stderr}"
    );
    assert!(stderr.contains("failed: every solve failed"), "{stderr}");
}
