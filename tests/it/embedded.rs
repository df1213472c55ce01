//! The shipped configs as a newcomer meets them: each command with an
//! obvious scenario runs it from any directory without `--config`, and
//! `rhcd config` lists and prints them. Every command runs in a temporary
//! directory, away from the repository's config/.

use crate::common::*;
use crate::daemon::RT_LOCK;
use crate::lifecycle::{final_summary, signal, wait_with_deadline};
use crate::run_assert::assert_run;
use std::path::PathBuf;
use std::process::{Output, Stdio};

/// An empty directory of this test's own, to run the binary in.
fn elsewhere(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rhcd-embedded-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the binary in `dir` with `args` to its end.
fn rhcd_in(dir: &PathBuf, args: &[&str]) -> Output {
    rhcd_command().current_dir(dir).args(args).output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).unwrap()
}

/// The stems of the repository's config/*.toml.
fn config_stems() -> Vec<String> {
    let mut stems: Vec<String> = std::fs::read_dir(repo_file("config"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_str().unwrap().to_string())
        .collect();
    stems.sort();
    assert!(stems.len() >= 6, "{stems:?}");
    stems
}

#[test]
fn figures_without_a_config_runs_the_paper_from_any_directory() {
    // Whole simulations in a child process: not beside a timed daemon test.
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = elsewhere("figures");
    let out = rhcd_in(&dir, &["figures", "--out-dir", "fig"]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    for cost in ["128.9184", "187.7863", "182.1678", "181.2743"] {
        assert!(stdout.contains(cost), "{cost} missing from\n{stdout}");
    }
    // `--out-dir` is taken from the directory the command runs in.
    assert!(dir.join("fig/fig5_x4.svg").is_file());
}

#[test]
fn config_show_prints_the_shipped_file_byte_for_byte() {
    let dir = elsewhere("show");
    for stem in ["soak", "paper"] {
        let out = rhcd_in(&dir, &["config", "show", stem]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let file = std::fs::read(repo_file(&format!("config/{stem}.toml"))).unwrap();
        assert_eq!(out.stdout, file, "{stem}");
        assert!(out.stderr.is_empty(), "{}", text(&out.stderr));
    }
}

#[test]
fn config_list_names_every_shipped_file_with_a_description() {
    let out = rhcd_in(&elsewhere("list"), &["config", "list"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let names: Vec<&str> = stdout
        .lines()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(names, config_stems(), "{stdout}");
    for line in stdout.lines() {
        let description = line.split_once("  ").unwrap().1.trim();
        assert!(description.len() >= 10, "{line}");
    }
    assert!(
        stdout.contains("Long-running scenario for the daemon"),
        "{stdout}"
    );
}

#[test]
fn an_unknown_name_is_a_config_error_listing_the_known_ones() {
    let out = rhcd_in(&elsewhere("unknown"), &["config", "show", "soak.toml"]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(78), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.starts_with("rhcd: config error: "), "{stderr}");
    for stem in config_stems() {
        assert!(stderr.contains(&stem), "{stem} missing from {stderr}");
    }
    assert!(out.stdout.is_empty());
}

#[test]
fn a_repository_path_outside_the_repository_says_the_config_is_built_in() {
    let dir = elsewhere("path");
    let out = rhcd_in(
        &dir,
        &[
            "figures",
            "--config",
            "config/paper.toml",
            "--out-dir",
            "fig",
        ],
    );
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(78), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("rhcd config show paper > paper.toml"),
        "{stderr}"
    );
    assert!(
        !dir.join("fig").exists(),
        "nothing may run before the config"
    );
}

#[test]
fn run_without_a_config_runs_the_soak_schedule_and_ends_0() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = elsewhere("run");
    let args = ["run", "--duration", "1", "--log-format", "json"];
    let out = rhcd_in(&dir, &args);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains(r#"config: embedded \"soak\""#), "{stderr}");
    let summary = final_summary(&stderr);
    assert_run!(summary, summary["cycles"].as_u64().unwrap() > 500);
    assert_run!(summary, summary["non_finite_inputs"] == 0);
}

#[test]
fn an_embedded_config_has_no_file_so_sighup_is_refused_and_the_run_goes_on() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = elsewhere("hup");
    let mut child = rhcd_command()
        .current_dir(&dir)
        .args(["run", "--duration", "3", "--log-format", "json"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    signal(&child, libc::SIGHUP);
    let status = wait_with_deadline(&mut child, 10.0).expect("exited");
    let mut stderr = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    assert_eq!(status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("reload refused: no config file to read"),
        "{stderr}"
    );
    // It ran its whole duration: the refusal stopped nothing.
    let summary = final_summary(&stderr);
    assert_run!(summary, summary["t_s"].as_f64().unwrap() > 2.5);
}

#[test]
fn the_soak_schedule_takes_commands_at_rhcd_sock_where_it_starts() {
    // config/soak.toml's service.control_socket is "rhcd.sock", relative:
    // two daemons in two directories each have their own.
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = elsewhere("ctl");
    let socket = dir.join("rhcd.sock");
    let mut child = rhcd_command()
        .current_dir(&dir)
        .args(["run", "--duration", "20", "--log-format", "json"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    crate::service::Client::connect(&socket);
    let (code, out) = crate::ctl::ctl(&socket, &["stats"]);
    assert_eq!(code, Some(0), "{out}");
    assert!(out.contains("\"cycles\":"), "{out}");
    // A second daemon in the same directory is refused at once, in one line
    // naming the path; the first goes on.
    let second = rhcd_in(&dir, &["run", "--duration", "5"]);
    let stderr = text(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("service.control_socket = rhcd.sock: another rhcd listens there"),
        "{stderr}"
    );
    let (code, out) = crate::ctl::ctl(&socket, &["stop"]);
    assert_eq!((code, out.trim()), (Some(0), r#"{"ok":true}"#));
    let status = wait_with_deadline(&mut child, 5.0).expect("stopped by the command");
    assert_eq!(status.code(), Some(0));
    assert!(!socket.exists(), "the daemon removes its socket");
}
