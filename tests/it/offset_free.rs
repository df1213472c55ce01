//! Offset-free control: `[estimator] kind = "disturbance"` learns a
//! constant push from the samples and the plans cancel it.

use crate::common::*;
use rhcd::config::Config;
use rhcd::config::raw::Overrides;
use rhcd::control::Strategy;

/// config/unicycle-constrained.toml pushed by a constant (0.2, 0.1) m/s²
/// on its output point, with `estimator` appended.
fn pushed(estimator: &str) -> Config {
    let text = std::fs::read_to_string(repo_file("config/unicycle-constrained.toml"))
        .unwrap()
        .replace(
            "kind = \"paper\"        # on the output point's acceleration, as in eq. 22\namplitude = 0.5",
            "kind = \"constant\"\naccel = [0.2, 0.1]",
        );
    assert!(text.contains("accel = [0.2, 0.1]"));
    Config::parse(&(text + estimator), "pushed.toml", &Overrides::default()).unwrap()
}

fn final_error(r: &rhcd::sim::SimReport) -> f64 {
    let end = r.tracking.ends.last().expect("a dwell end");
    assert!(end.last);
    end.error
}

#[test]
fn a_constant_push_is_held_off_the_set_point_without_the_estimator_and_not_with_it() {
    let off = simulate(&pushed(""), Strategy::Modified);
    let on = simulate(
        &pushed("\n[estimator]\nkind = \"disturbance\"\n"),
        Strategy::Modified,
    );
    // Without it the plans rest where the push balances the cost's pull:
    // 0.330 m measured on this config.
    assert!(final_error(&off) > 0.3, "{}", final_error(&off));
    assert_eq!(off.stats.estimator.innovations, 0);
    assert!(final_error(&on) < 0.005, "{}", final_error(&on));
    assert_eq!(on.stats.fallbacks, 0);
    assert_eq!(on.optimizer_failures, 0);
    // The estimate is the push on (v', omega') at the final heading, by
    // the output point's kinematics p = (x + La cos θ, y + La sin θ) at
    // rest: p'' = v' (cos θ, sin θ) + La ω' (−sin θ, cos θ), so
    // v' = cos θ gx + sin θ gy and ω' = (−sin θ gx + cos θ gy) / La.
    let theta = on
        .final_state
        .iter()
        .find(|(n, _)| *n == "theta")
        .unwrap()
        .1;
    let (s, c) = theta.sin_cos();
    let expected = [c * 0.2 + s * 0.1, (-s * 0.2 + c * 0.1) / 0.25];
    let d = on.stats.estimator.disturbance;
    for k in 0..2 {
        assert!(
            (d[k] - expected[k]).abs() < 2e-3,
            "{d:?} against {expected:?}"
        );
    }
    // One innovation per tick after the first; a constant push is
    // predicted to within a small fraction of a tick's push (0.2 m/s² over
    // 1 ms is 2e-4 m/s).
    assert_eq!(on.stats.estimator.innovations, 19_999);
    assert!(on.stats.estimator.innovation_rms < 2e-4);
}

#[test]
fn the_estimator_is_refused_for_a_model_whose_inputs_cannot_cancel_the_push() {
    // The cart-pole's one force cannot hold both the cart's and the pole's
    // accelerations against a push.
    let text = std::fs::read_to_string(repo_file("config/cartpole.toml")).unwrap()
        + "\n[estimator]\nkind = \"disturbance\"\n";
    let cfg = Config::parse(&text, "cartpole.toml", &Overrides::default()).unwrap();
    let Err(err) = rhcd::sim::run(&cfg, &rhcd::sim::SimOptions::default()) else {
        panic!("a cart-pole with the estimator was run");
    };
    let err = err.to_string();
    assert!(err.contains("estimator.kind"), "{err}");
    assert!(
        err.contains("cannot hold its set point against a push on"),
        "{err}"
    );
}

#[test]
fn an_estimator_time_constant_out_of_range_names_the_key() {
    let err = Config::parse(
        &(std::fs::read_to_string(repo_file("config/unicycle-constrained.toml")).unwrap()
            + "\n[estimator]\nkind = \"disturbance\"\ntime_constant = 0.0\n"),
        "x.toml",
        &Overrides::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("estimator.time_constant = 0"), "{err}");
}

/// The daemon in wall-clock time, the plant in process: the same push is
/// learnt and cancelled, and the summary shows the estimate.
#[test]
fn the_daemon_learns_and_cancels_a_constant_push_and_reports_the_estimate() {
    let _guard = crate::daemon::RT_LOCK
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("rhcd-offset-free-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let record = dir.join("run.csv");
    let opts = rhcd::rt::RunOptions {
        duration: Some(20.0),
        record: Some(record.clone()),
        ..Default::default()
    };
    let cfg = pushed("\n[estimator]\nkind = \"disturbance\"\n");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let summary = rhcd::rt::run(&cfg, &opts, stop).unwrap();
    let text = std::fs::read_to_string(&record).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let last: Vec<f64> = lines
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let error = (last[col("x1")] - last[col("r_x")]).hypot(last[col("x3")] - last[col("r_y")]);
    // 0.0014 m and 0.014 m measured in two runs here after 20 s (0.330 m
    // without the estimator): the push is learnt in a fraction of a
    // second, but the unicycle's heading settles slowly, and how far it
    // has got by then varies with the missed periods of a loaded machine.
    assert!(
        error < 0.05,
        "final error {error} m at t = {}, {} missed periods",
        last[0],
        summary.missed_periods
    );
    // As in the simulation: the push on (v', omega') at the final heading.
    let (s, c) = last[col("theta")].sin_cos();
    let expected = [c * 0.2 + s * 0.1, (-s * 0.2 + c * 0.1) / 0.25];
    let got = [
        summary.disturbance_estimate_0,
        summary.disturbance_estimate_1,
    ];
    for k in 0..2 {
        assert!(
            (got[k] - expected[k]).abs() < 5e-3,
            "{got:?} against {expected:?}"
        );
    }
    assert!(summary.innovation_rms > 0.0 && summary.innovation_rms < 1e-3);
}
