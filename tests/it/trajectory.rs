//! A reference as a trajectory over the horizon: config/figure_eight.toml
//! (the kinematic unicycle's point ahead on a figure-eight, 1 m by 0.5 m,
//! period 20 s) tracked with preview and without, and hostile CSV files.
//!
//! The errors are measured here, from the rows `simulate` wrote, against
//! the figure-eight's formula (not the CSV the controller read): the point
//! ahead is (x + la cos θ, y + la sin θ) with the model's la = 0.25 m
//! (`rhcd models`), and r(t) = (0.5 sin ωt, 0.25 sin 2ωt), ω = 2π/20.

use crate::common::*;
use rhcd::config::{Config, raw::Overrides};
use rhcd::sim::{self, SimOptions};
use std::path::PathBuf;

const LA: f64 = 0.25;

/// r(t) of the figure-eight, from its definition.
fn eight(t: f64) -> (f64, f64) {
    let w = 2.0 * std::f64::consts::PI / 20.0;
    (0.5 * (w * t).sin(), 0.25 * (2.0 * w * t).sin())
}

/// (RMS, max) of |point ahead − r(t)| over the rows at t ≥ `after`, from
/// columns t, x, y, theta.
fn errors(columns: [&[f64]; 4], after: f64) -> (f64, f64) {
    let [t, x, y, th] = columns;
    let (mut sum, mut n, mut max) = (0.0, 0usize, 0.0f64);
    for i in (0..t.len()).filter(|&i| t[i] >= after) {
        let (rx, ry) = eight(t[i]);
        let e = (x[i] + LA * th[i].cos() - rx).hypot(y[i] + LA * th[i].sin() - ry);
        (sum, n, max) = (sum + e * e, n + 1, max.max(e));
    }
    assert!(n > 0);
    ((sum / n as f64).sqrt(), max)
}

/// A fresh empty directory of this test's own.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rhcd-traj-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The figure-eight previewed, run by the binary from another directory
/// (the CSV is found beside the config): the point ahead stays within
/// 0.03 m RMS of the curve after its first 2 s, and the printed tracking
/// error is the one its rows show.
#[test]
fn a_previewed_figure_eight_is_tracked_within_three_centimetres() {
    let dir = scratch("preview");
    let config = repo_file("config/figure_eight.toml");
    let out = rhcd_command()
        .current_dir(&dir)
        .args([
            "simulate",
            "--config",
            config.to_str().unwrap(),
            "--out",
            "run.csv",
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join("run.csv")).unwrap();
    let mut lines = text.lines();
    let names: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| names.iter().position(|c| *c == n).unwrap();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let get = |n: &str| -> Vec<f64> { rows.iter().map(|r| r[col(n)]).collect() };
    let (t, x, y, th) = (get("t"), get("x"), get("y"), get("theta"));
    let (rms, max) = errors([&t, &x, &y, &th], 2.0);
    eprintln!("previewed: rms {rms:.5} m, max {max:.5} m after 2 s");
    assert!(rms <= 0.03, "rms {rms} m");
    // The whole run's, as printed (6 decimals): the same distance from t = 0,
    // to the reference in force as the rows record it (r_x, r_y: the CSV's
    // rows interpolated, within 3e-5 m of the formula).
    let (rx, ry) = (get("r_x"), get("r_y"));
    let e: Vec<f64> = (0..t.len())
        .map(|i| (x[i] + LA * th[i].cos() - rx[i]).hypot(y[i] + LA * th[i].sin() - ry[i]))
        .collect();
    let all_rms = (e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64).sqrt();
    let all_max = e.iter().copied().fold(0.0, f64::max);
    let line = stdout
        .lines()
        .find(|l| l.starts_with("tracking error"))
        .unwrap_or_else(|| panic!("no tracking error in\n{stdout}"));
    assert!(
        line.contains(&format!("rms {all_rms:.6} m")),
        "{line} vs {all_rms}"
    );
    assert!(
        line.contains(&format!("max {all_max:.6} m")),
        "{line} vs {all_max}"
    );
}

/// The same curve chased: each plan solved for the set point at its start,
/// held over its horizon, as a set point moved every sampling period. The
/// preview's error is a fraction of it.
#[test]
fn chasing_the_figure_eight_without_preview_tracks_it_worse() {
    let run = |chase: bool| {
        let mut cfg = load("config/figure_eight.toml");
        cfg.simulation.duration_ticks = 30_000;
        if chase {
            cfg.reference = cfg.reference.chased();
        }
        let r = sim::run(&cfg, &SimOptions::default()).unwrap();
        let c = |n: &str| r.trace.column(n).unwrap();
        let (t, x, y, th) = (c("t"), c("x"), c("y"), c("theta"));
        errors([&t, &x, &y, &th], 2.0)
    };
    let (previewed, _) = run(false);
    let (chased, chased_max) = run(true);
    eprintln!(
        "rms after 2 s: previewed {previewed:.5} m, chased {chased:.5} m (max {chased_max:.5})"
    );
    assert!(
        chased > 2.0 * previewed,
        "chased {chased} vs previewed {previewed}"
    );
}

/// `config` with `reference.trajectory = "t.csv"`, the CSV `csv` beside it.
fn with_csv(name: &str, csv: &str) -> Result<Config, String> {
    let dir = scratch(name);
    let text = std::fs::read_to_string(repo_file("config/figure_eight.toml"))
        .unwrap()
        .replace("\"figure_eight.csv\"", "\"t.csv\"");
    std::fs::write(dir.join("c.toml"), text).unwrap();
    std::fs::write(dir.join("t.csv"), csv).unwrap();
    // The file as the message names it: from the config's directory.
    Config::load(&dir.join("c.toml"), &Overrides::default())
        .map_err(|e| e.to_string().replace(&format!("{}/", dir.display()), ""))
}

#[test]
fn a_hostile_trajectory_file_is_refused_with_its_line_and_column() {
    let cases: &[(&str, &str, &str)] = &[
        ("empty", "", "t.csv:1: reference.trajectory: empty file"),
        (
            "header",
            "t,p_x,p_y\n",
            "t.csv:2: reference.trajectory: no rows",
        ),
        (
            "unknown",
            "t,p_x,p_z\n0,0,0\n",
            "t.csv:1: reference.trajectory: unknown column \"p_z\"",
        ),
        (
            "missing",
            "t,p_x\n0,0\n",
            "t.csv:1: reference.trajectory: missing column \"p_y\"",
        ),
        (
            "twice",
            "t,p_x,p_x\n0,0,0\n",
            "t.csv:1: reference.trajectory: column \"p_x\" twice",
        ),
        (
            "nan",
            "t,p_x,p_y\n0,0,0\n\n1,NaN,0\n",
            "t.csv:4: column p_x: reference.trajectory: NaN is not a finite number",
        ),
        (
            "word",
            "t,p_x,p_y\n0,0,0\n1,0,zero\n",
            "t.csv:3: column p_y: reference.trajectory: \"zero\" is not a number",
        ),
        (
            "back",
            "t,p_x,p_y\n0,0,0\n1,0,0\n0.5,0,0\n",
            "t.csv:4: column t: reference.trajectory: t = 0.5 is not after the row before's t = 1",
        ),
        (
            "ragged",
            "t,p_x,p_y\n0,0\n",
            "t.csv:2: reference.trajectory: 2 cells; the header has 3",
        ),
        (
            "far",
            "t,p_x,p_y\n0,0,0\n1,1e6,0\n",
            "reference.trajectory = \"t.csv\": its set point at t = 1 (1000000, 0)",
        ),
    ];
    for (name, csv, want) in cases {
        let e = with_csv(name, csv)
            .err()
            .unwrap_or_else(|| panic!("{name}: accepted"));
        assert!(e.starts_with(want), "{name}: {e}\n  wanted {want}");
    }
    // One row past the documented limit of 1000, on line 1002.
    let mut many = String::from("t,p_x,p_y\n");
    for i in 0..=1000 {
        many.push_str(&format!("{i},0,0\n"));
    }
    let e = with_csv("many", &many).unwrap_err();
    assert!(
        e.starts_with("t.csv:1002: reference.trajectory: more than 1000 rows"),
        "{e}"
    );
    // A file that is not there is refused naming the key, as written, and
    // where it was looked for.
    let dir = scratch("absent");
    let text = std::fs::read_to_string(repo_file("config/figure_eight.toml"))
        .unwrap()
        .replace("\"figure_eight.csv\"", "\"nowhere.csv\"");
    std::fs::write(dir.join("c.toml"), text).unwrap();
    let e = Config::load(&dir.join("c.toml"), &Overrides::default())
        .unwrap_err()
        .to_string();
    let want = format!(
        "reference.trajectory = \"nowhere.csv\": {}/nowhere.csv: cannot read it: ",
        dir.display()
    );
    assert!(e.starts_with(&want), "{e}\n  wanted {want}");
    // Columns in another order are the same trajectory.
    let cfg = with_csv("order", "p_y,t,p_x\n2,0,1\n4,2,3\n").unwrap();
    assert_eq!(
        cfg.reference.at(1.0),
        nalgebra::Vector4::new(2.0, 0.0, 3.0, 0.0)
    );
}

#[test]
fn a_trajectory_goes_with_no_waypoints() {
    let text = std::fs::read_to_string(repo_file("config/figure_eight.toml")).unwrap();
    let both = text.replace("loop = true", "loop = true\nwaypoints = [[1.0, 1.0]]");
    let e = Config::parse(&both, "both", &Overrides::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("reference.trajectory = \"figure_eight.csv\": not with reference.waypoints"),
        "{e}"
    );
    let bare = text.replace("trajectory = \"figure_eight.csv\"", "");
    let e = Config::parse(&bare, "bare", &Overrides::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("reference.loop = true: needs reference.trajectory"),
        "{e}"
    );
}

/// The daemon on the figure-eight: its summary's tracking error is the
/// one its `--record` rows show (each recorded tick's point ahead against
/// the r_x, r_y it regulated to), whatever the machine's load did to the
/// run.
#[test]
fn the_daemons_summary_gives_the_tracking_error_its_record_shows() {
    use rhcd::rt::{self, RunOptions};
    use std::sync::{Arc, atomic::AtomicBool};
    let dir = scratch("daemon");
    let cfg = load("config/figure_eight.toml");
    let opts = RunOptions {
        duration: Some(3.0),
        record: Some(dir.join("record.csv")),
        ..Default::default()
    };
    let s = {
        let _guard = crate::daemon::RT_LOCK
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        rt::run(&cfg, &opts, Arc::new(AtomicBool::new(false))).unwrap()
    };
    let text = std::fs::read_to_string(dir.join("record.csv")).unwrap();
    let mut lines = text.lines();
    let names: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| names.iter().position(|c| *c == n).unwrap();
    let (x, y, th, rx, ry) = (col("x"), col("y"), col("theta"), col("r_x"), col("r_y"));
    let e: Vec<f64> = lines
        .map(|l| {
            let r: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            (r[x] + LA * r[th].cos() - r[rx]).hypot(r[y] + LA * r[th].sin() - r[ry])
        })
        .collect();
    assert!(e.len() > 1000, "{} rows", e.len());
    let rms = (e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64).sqrt();
    let max = e.iter().copied().fold(0.0, f64::max);
    eprintln!(
        "daemon: rms {rms:.5} m, max {max:.5} m over {} ticks",
        e.len()
    );
    assert!(
        (s.tracking_error_rms - rms).abs() < 1e-9,
        "{} vs {rms}",
        s.tracking_error_rms
    );
    assert!(
        (s.tracking_error_max - max).abs() < 1e-9,
        "{} vs {max}",
        s.tracking_error_max
    );
    assert!(rms > 0.0);
}

/// The paper's controller on a trajectory: solved (by DDP, its Riccati
/// roll-out refusing a moving reference) with no failure, its tracking
/// error measured at every tick, and no per-tick "dwell" lines.
#[test]
fn the_papers_controller_follows_a_trajectory_without_dwells() {
    let csv = repo_file("config/figure_eight.csv");
    let cfg = paper_plus(&format!(
        "[reference]\ntrajectory = {:?}\nloop = true",
        csv.display().to_string()
    ));
    let r = sim::run(&cfg, &SimOptions::default()).unwrap();
    assert_eq!(r.optimizer_failures, 0, "{:?}", r.last_failure);
    assert!(r.tracking.ends.is_empty(), "{:?}", r.tracking.ends.len());
    assert_eq!(r.tracking.error.ticks, cfg.simulation.duration_ticks);
}
