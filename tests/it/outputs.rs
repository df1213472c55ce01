//! Where `rhcd` writes (the record, stdout, stderr) meeting a full disk, a
//! FIFO without a reader, a reader that goes away or stops reading, or a
//! path that cannot be created: control and shutdown never wait on them.
//! And what its CSV files spell alike.

use crate::common::*;
use crate::daemon::RT_LOCK;
use crate::lifecycle::{final_summary, signal, spawn_daemon, wait_with_deadline};
use crate::run_assert::assert_run;

#[test]
fn a_full_disk_stops_the_record_not_the_control() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let out = rhcd(&[
        "run",
        "--config",
        repo_file("config/paper.toml").to_str().unwrap(),
        "--duration",
        "2",
        "--log-format",
        "json",
        "--record",
        "/dev/full",
    ]);
    let stderr = String::from_utf8(out.stderr).unwrap();
    // The reporter died at its first write, and the daemon ran on without
    // summaries, before.
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let s = final_summary(&stderr);
    assert_run!(s, s["record_errors"] == 1);
    assert_run!(s, s["cycles"].as_u64().unwrap() > 1_500);
    let errors = stderr
        .lines()
        .filter(|l| l.contains("\"level\":\"ERROR\""))
        .count();
    assert_eq!(errors, 1, "{stderr}");
}

#[test]
fn a_record_fifo_without_a_reader_is_refused_at_once() {
    let fifo = std::env::temp_dir().join(format!("rhcd-fifo-{}", std::process::id()));
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo(3) on a NUL-terminated path we own.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let started = std::time::Instant::now();
    let mut child = rhcd_command()
        .args([
            "run",
            "--config",
            repo_file("config/paper.toml").to_str().unwrap(),
        ])
        .args(["--duration", "2", "--record", fifo.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // It hung, ignoring --duration and the first SIGTERM, before.
    let status = wait_with_deadline(&mut child, 1.0).expect("refused at once");
    let _ = std::fs::remove_file(&fifo);
    let mut stderr = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    assert_eq!(status.code(), Some(1), "{stderr}");
    assert!(started.elapsed().as_secs_f64() < 1.0);
    let last = stderr.lines().last().unwrap();
    assert!(last.contains("cannot write the record"), "{stderr}");
    // The OS's reason once, not twice.
    assert_eq!(last.matches("os error").count(), 1, "{last}");
}

#[test]
fn closed_or_full_stdout_ends_quietly_or_with_one_line() {
    let cfg = repo_file("config/paper.toml");
    let cfg = cfg.to_str().unwrap();
    // `figures | head -1`: the reader goes after one line. Both ends of a
    // pipe are ours: read one line, close the read end, and wait.
    let dir = std::env::temp_dir().join(format!("rhcd-pipe-{}", std::process::id()));
    let mut child = rhcd_command()
        .args([
            "figures",
            "--config",
            cfg,
            "--out-dir",
            dir.to_str().unwrap(),
        ])
        .args(["--duration", "2"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    drop(stdout);
    let status = wait_with_deadline(&mut child, 20.0).expect("finished");
    let mut stderr = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    // It panicked with exit 101 before.
    assert_eq!(status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    // `simulate > /dev/full`: one line naming the error, exit 1.
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = rhcd_command()
        .args(["simulate", "--config", cfg, "--duration", "1"])
        .stdout(full)
        .output()
        .unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("No space left on device"), "{stderr}");
}

#[test]
fn outputs_are_opened_before_the_work() {
    let cfg = repo_file("config/paper.toml");
    let started = std::time::Instant::now();
    let out = rhcd(&[
        "simulate",
        "--config",
        cfg.to_str().unwrap(),
        "--duration",
        "9000",
        "--out",
        "/nonexistent-dir/x.csv",
    ]);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("cannot create /nonexistent-dir/x.csv"),
        "{stderr}"
    );
    // 9000 s of simulation take far longer than this: it never started.
    assert!(started.elapsed().as_secs_f64() < 1.0);
    let out = rhcd(&[
        "figures",
        "--config",
        cfg.to_str().unwrap(),
        "--duration",
        "9000",
        "--out-dir",
        "/proc/rhcd-figures",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(started.elapsed().as_secs_f64() < 2.0);
}

#[test]
fn a_reader_that_stops_reading_stderr_costs_log_lines_not_control() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    // A summary every 0.1 s (about 13 kB/s of JSON) into a pipe nobody
    // reads: the pipe's 64 kB are full after about 5 s.
    let text = std::fs::read_to_string(repo_file("config/paper.toml")).unwrap();
    let path = std::env::temp_dir().join(format!("rhcd-chatty-{}.toml", std::process::id()));
    std::fs::write(&path, format!("{text}\n[report]\nsummary_interval = 0.1\n")).unwrap();
    let record = std::env::temp_dir().join(format!("rhcd-chatty-{}.csv", std::process::id()));
    let mut child = rhcd_command()
        .args([
            "run",
            "--config",
            path.to_str().unwrap(),
            "--log-format",
            "json",
        ])
        .args(["--record", record.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_secs(8));
    signal(&child, libc::SIGTERM);
    let stopping = std::time::Instant::now();
    // SIGTERM took 4-9 s before; now the reporter never waits on stderr and
    // the log writer gives up flushing after about 1 s.
    let status = wait_with_deadline(&mut child, 2.0).expect("stopped within 2 s");
    assert_eq!(status.code(), Some(0));
    assert!(stopping.elapsed().as_secs_f64() < 2.0);
    // Every tick is in the record (records were lost before): 8 s at 1 ms.
    let rows = std::fs::read_to_string(&record).unwrap().lines().count() - 1;
    assert!((7_500..=8_200).contains(&rows), "{rows} rows");
    let _ = std::fs::remove_file(&record);
    let _ = std::fs::remove_file(&path);
}

#[test]
fn logs_off_a_terminal_have_no_colour_and_the_summary_has_the_peak_memory() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let cfg = repo_file("config/paper.toml");
    let out = rhcd(&["run", "--config", cfg.to_str().unwrap(), "--duration", "1"]);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("kind=\"final\"") || stderr.contains("kind=final"),
        "{stderr}"
    );
    // ANSI escape codes were written into pipes and files before.
    assert!(!stderr.contains('\u{1b}'), "{stderr:?}");
    let mut child = spawn_daemon("config/paper.toml", &["--duration", "1"]);
    let status = wait_with_deadline(&mut child, 3.0).expect("ran its duration");
    assert_eq!(status.code(), Some(0));
    let mut stderr = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    let s = final_summary(&stderr);
    let (now, peak) = (
        s["rss_kib"].as_u64().unwrap(),
        s["rss_peak_kib"].as_u64().unwrap(),
    );
    assert!(peak >= now && now > 1_000, "{now} KiB now, {peak} KiB peak");
}

#[test]
fn the_plan_spells_its_missing_last_inputs_nan_as_every_csv_does() {
    let dir = std::env::temp_dir().join(format!("rhcd-plan-nan-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plan = dir.join("plan.csv");
    let cfg = repo_file("config/paper.toml");
    let out = rhcd(&[
        "solve",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        plan.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{out:?}");
    let text = std::fs::read_to_string(&plan).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(header, ["t", "x1", "x2", "x3", "x4", "u1", "u2"]);
    // No input is held after the last node: NaN, where it was an empty cell.
    let last: Vec<&str> = text.lines().last().unwrap().split(',').collect();
    assert_eq!(&last[5..], ["NaN", "NaN"], "{last:?}");
    assert!(
        last[..5]
            .iter()
            .all(|v| v.parse::<f64>().unwrap().is_finite())
    );
    assert!(!text.contains(",,") && !text.lines().any(|l| l.ends_with(',')));
    let _ = std::fs::remove_dir_all(dir);
}
