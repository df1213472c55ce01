//! The built binary: outputs, and config errors (exit 78, one line naming the key).

use crate::common::*;
use std::process::Output;

/// Runs the binary and checks it succeeded.
fn rhcd_ok(args: &[&str]) -> Output {
    let out = rhcd(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("rhcd-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn simulate_writes_one_row_per_tick_and_reports_the_library_cost() {
    let dir = temp_dir("simulate");
    let csv = dir.join("run.csv");
    let cfg = repo_file("config/paper.toml");
    let out = rhcd_ok(&[
        "simulate",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x1,x2,x3,x4,u1,u2,r_x,r_y"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 20_000);
    // The paper regulates to the origin.
    assert_eq!(rows[0], "0,6,2,5,-4,0,0,0,0");
    let last_t: f64 = rows[19_999].split(',').next().unwrap().parse().unwrap();
    assert!((last_t - 19.999).abs() < 1e-9);
    let stdout = String::from_utf8(out.stdout).unwrap();
    let cost: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("closed-loop cost: "))
        .unwrap()
        .parse()
        .unwrap();
    let lib = simulate(&paper(), rhcd::control::Strategy::Modified);
    assert!((cost - lib.cost).abs() < 1e-5, "{cost} vs {}", lib.cost);
}

#[test]
fn unicycle_csv_has_output_coordinates_then_its_own_states_and_inputs() {
    let dir = temp_dir("unicycle");
    let csv = dir.join("u.csv");
    let cfg = repo_file("config/unicycle.toml");
    let out = rhcd_ok(&[
        "simulate",
        "--config",
        cfg.to_str().unwrap(),
        "--duration",
        "1",
        "--strategy",
        "feedback",
        "--out",
        csv.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(
        text.lines().next(),
        Some("t,x1,x2,x3,x4,u1,u2,x,y,theta,v,omega,F,tau,r_x,r_y")
    );
    assert_eq!(text.lines().count(), 1 + 1000);
    assert!(String::from_utf8_lossy(&out.stdout).contains("strategy: feedback"));
}

#[test]
fn figures_writes_four_svgs_and_a_cost_table() {
    let dir = temp_dir("figures");
    let cfg = repo_file("config/paper.toml");
    let out = rhcd_ok(&[
        "figures",
        "--config",
        cfg.to_str().unwrap(),
        "--out-dir",
        dir.to_str().unwrap(),
    ]);
    for f in ["fig2_x1.svg", "fig3_x2.svg", "fig4_x3.svg", "fig5_x4.svg"] {
        let svg = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(svg.starts_with("<svg"), "{f}");
        for label in ["ideal", "unmodified", "modified", "t (s)"] {
            assert!(svg.contains(label), "{f} lacks {label}");
        }
    }
    let stdout = String::from_utf8(out.stdout).unwrap();
    let costs: Vec<f64> = ["ideal", "unmodified", "modified", "feedback"]
        .iter()
        .map(|s| {
            let line = stdout
                .lines()
                .find(|l| l.starts_with(&format!("| {s} ")))
                .unwrap();
            line.split('|').nth(2).unwrap().trim().parse().unwrap()
        })
        .collect();
    // Zero computation time is the best; modified beats unmodified.
    assert!(costs[0] < costs[2] && costs[2] < costs[1], "{costs:?}");
}

/// Runs `simulate` on config/paper.toml edited by `from` → `to` (plus extra
/// arguments) and returns its stderr, checking exit code 78 and one line.
fn config_error(from: &str, to: &str, extra: &[&str]) -> String {
    let dir = temp_dir("config");
    let text = std::fs::read_to_string(repo_file("config/paper.toml")).unwrap();
    assert!(text.contains(from), "paper.toml has no {from:?}");
    let path = dir.join(format!("{:x}.toml", hash(from, to)));
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    let csv = dir.join("never.csv");
    let mut args = vec![
        "simulate",
        "--config",
        path.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = rhcd(&args);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(78), "{from:?} -> {to:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
    assert!(!csv.exists(), "nothing may run before validation");
    stderr
}

fn hash(a: &str, b: &str) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    (a, b).hash(&mut h);
    h.finish()
}

#[test]
fn each_config_error_names_its_key_and_value_and_exits_78() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "horizon = 5.0",
            "horizon = = 5.0",
            &[".toml:14:11: ", "extra `=`"],
        ),
        (
            "horizon = 5.0",
            "horizon = 5.0\nhorizn = 3.0",
            &["unknown field", "horizn", "did you mean `horizon`?"],
        ),
        ("horizon = 5.0", "", &["missing field", "horizon"]),
        (
            "horizon = 5.0",
            "horizon = -5.0",
            &["ocp.horizon = -5", "positive"],
        ),
        (
            "horizon = 5.0",
            "horizon = 0.0",
            &["ocp.horizon = 0", "positive"],
        ),
        ("step = 0.05", "step = 0.0", &["ocp.step = 0", "positive"]),
        (
            "sampling_period = 0.5",
            "sampling_period = 6.0",
            &["control.sampling_period = 6", "ocp.horizon"],
        ),
        (
            "sampling_period = 0.5",
            "sampling_period = 0.52",
            &["control.sampling_period = 0.52", "multiple of ocp.step"],
        ),
        (
            "q = [1.0, 1.0, 1.0, 1.0]",
            "q = [[1, 2, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
            &["ocp.q = ", "symmetric positive-definite"],
        ),
        (
            "q = [1.0, 1.0, 1.0, 1.0]",
            "q = [1.0, -1.0, 1.0, 1.0]",
            &["ocp.q = [1.0, -1.0, 1.0, 1.0]", "positive-definite"],
        ),
        (
            "r = [1.0, 1.0]",
            "r = [1.0, 0.0]",
            &["ocp.r = [1.0, 0.0]", "positive-definite"],
        ),
        (
            "r = [1.0, 1.0]",
            "r = [1.0]",
            &["ocp.r = [1.0]", "2 numbers"],
        ),
        (
            "kappa = 0.1",
            "kappa = 0.9",
            &["ocp.terminal.kappa = 0.9", "0.866025"],
        ),
        (
            "kappa = 0.1",
            "kappa = -0.1",
            &["ocp.terminal.kappa = -0.1", "out of range"],
        ),
        (
            "strategy = \"modified\"",
            "strategy = \"bogus\"",
            &["control.strategy = \"bogus\"", "unknown strategy"],
        ),
        (
            "kind = \"paper\"",
            "kind = \"hurricane\"",
            &["disturbance.kind = \"hurricane\"", "unknown disturbance"],
        ),
    ];
    for (from, to, needles) in cases {
        let err = config_error(from, to, &[]);
        assert!(err.starts_with("rhcd: config error: "), "{err}");
        for n in *needles {
            assert!(err.contains(n), "{from:?} -> {to:?}: {err:?} lacks {n:?}");
        }
    }
    // On the command line a strategy is one of its four names: another is a
    // usage error (exit 2) that lists them, before anything runs.
    let csv = temp_dir("config").join("never.csv");
    let cfg = repo_file("config/paper.toml");
    let out = rhcd(&[
        "simulate",
        "--config",
        cfg.to_str().unwrap(),
        "--strategy",
        "fastest",
        "--out",
        csv.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("'fastest'")
            && stderr.contains("[possible values: ideal, unmodified, modified, feedback]"),
        "{stderr}"
    );
    assert!(!csv.exists());
}

#[test]
fn constrained_simulate_reports_both_costs_and_figures_handle_the_unicycle_configs() {
    let cfg = repo_file("config/unicycle-constrained.toml");
    let out = rhcd_ok(&["simulate", "--config", cfg.to_str().unwrap()]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    let value = |prefix: &str| -> f64 {
        stdout
            .lines()
            .find_map(|l| l.strip_prefix(prefix))
            .unwrap()
            .parse()
            .unwrap()
    };
    let (constrained, free) = (
        value("closed-loop cost: "),
        value("closed-loop cost without input bounds: "),
    );
    assert!(constrained > free, "{constrained} vs {free}");
    for config in [
        "config/unicycle-nonlinear.toml",
        "config/unicycle-constrained.toml",
    ] {
        let dir = temp_dir(&config.replace('/', "_"));
        let cfg = repo_file(config);
        let out = rhcd(&[
            "figures",
            "--config",
            cfg.to_str().unwrap(),
            "--out-dir",
            dir.to_str().unwrap(),
            "--duration",
            "4",
        ]);
        assert!(
            out.status.success(),
            "{config}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            std::fs::read_to_string(dir.join("fig5_x4.svg"))
                .unwrap()
                .contains("modified")
        );
    }
}

#[test]
fn negative_and_huge_durations_get_the_one_line_range_error() {
    let cfg = repo_file("config/paper.toml");
    let cfg = cfg.to_str().unwrap();
    for (command, value, needle) in [
        ("simulate", "-1", "simulation.duration = -1"),
        ("run", "-1", "--duration = -1"),
        ("run", "1e300", "--duration = 1.00000e300"),
    ] {
        let out = rhcd(&[command, "--config", cfg, "--duration", value]);
        let stderr = String::from_utf8(out.stderr).unwrap();
        assert_eq!(out.status.code(), Some(78), "{command} {value}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(stderr.contains(needle), "{stderr}");
    }
}

#[test]
fn an_oversized_config_file_is_refused_before_it_is_read() {
    let dir = temp_dir("oversized");
    let path = dir.join("big.toml");
    let text = std::fs::read_to_string(repo_file("config/paper.toml")).unwrap();
    std::fs::write(&path, format!("{text}\n#{}\n", "x".repeat(2 << 20))).unwrap();
    let out = rhcd(&["simulate", "--config", path.to_str().unwrap()]);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(78), "{stderr}");
    assert!(stderr.contains("at most 1048576 bytes"), "{stderr}");
    assert!(stderr.len() < 300, "{} bytes of message", stderr.len());
}

#[test]
fn a_tiny_or_huge_r_is_blamed_on_ocp_r_on_one_line() {
    // It was reported as `ocp.q = <a multi-line matrix>` before.
    for r in ["[1e-300, 1.0]", "[1e300, 1.0]"] {
        let err = config_error("r = [1.0, 1.0]", &format!("r = {r}"), &[]);
        assert!(err.starts_with("rhcd: config error: ocp.r = [["), "{err}");
        assert!(err.contains("CARE has no stabilizing solution"), "{err}");
    }
}

/// Runs `simulate` on config/paper.toml for `seconds` with `--out /dev/null`
/// and returns its peak resident memory (VmHWM), KiB, read just before exit.
fn simulate_peak_kib(seconds: &str) -> u64 {
    let cfg = repo_file("config/paper.toml");
    let mut child = rhcd_command()
        .args(["simulate", "--config", cfg.to_str().unwrap()])
        .args(["--duration", seconds, "--out", "/dev/null"])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak = 0;
    while child.try_wait().unwrap().is_none() {
        // VmHWM only grows: the last read before exit is the peak.
        if let Ok(s) = std::fs::read_to_string(&status_file)
            && let Some(kib) = s
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.split_whitespace().next()?.parse().ok())
        {
            peak = kib;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    assert!(child.wait().unwrap().success());
    peak
}

#[test]
fn simulate_streams_its_rows_in_constant_memory() {
    // 20 s and 400 s: holding the trace took 7 columns × 8 B a tick, 21 MiB
    // more for the long run. Streamed, the peak must not grow with it.
    let short = simulate_peak_kib("20");
    let long = simulate_peak_kib("400");
    assert!(short > 0 && long > 0);
    assert!(
        long < short + 4 * 1024,
        "{short} KiB for 20 s, {long} KiB for 400 s"
    );
    // Keeping every row in memory (figures) is capped instead.
    let mut cfg = paper();
    cfg.simulation.duration = 1e5;
    cfg.simulation.duration_ticks = 100_000_000;
    let err = rhcd::sim::run(&cfg, &Default::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("simulation.duration") && err.contains("in memory"),
        "{err}"
    );
}
