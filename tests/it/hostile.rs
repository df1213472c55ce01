//! Hostile input: every number of every shipped config replaced, one at a
//! time, by values an operator might type by mistake. Each run must end in
//! one of the designed ways: refused (exit 78, one line), a run whose every
//! printed number is finite (exit 0), or the supervisor's stop on a state it
//! cannot control (exit 1, a last line naming the safety trip, every printed
//! number finite). Never a panic, an abort or a hang.

use crate::common::{repo_file, rhcd_command};
use std::process::Stdio;
use std::sync::Mutex;
use std::time::{Duration, Instant};

const CONFIGS: [&str; 6] = [
    "config/paper.toml",
    "config/unicycle.toml",
    "config/unicycle-nonlinear.toml",
    "config/unicycle-constrained.toml",
    "config/soak.toml",
    "config/external.toml",
];

/// What replaces each number.
const VALUES: [&str; 9] = [
    "0", "-1", "1e-300", "1e300", "nan", "inf", "-inf", "1e-9", "1e9",
];

/// Longest a case may take before it counts as a hang, s.
const HANG: f64 = 60.0;

/// Byte ranges of the number literals of `text` (values only: after `=` on
/// a line, outside comments).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let code = line.split('#').next().unwrap();
        if let Some(eq) = code.find('=') {
            let bytes = code.as_bytes();
            let mut i = eq + 1;
            while i < code.len() {
                let starts = bytes[i].is_ascii_digit()
                    || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit));
                let inside_word =
                    i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_');
                if starts && !inside_word {
                    let mut j = i + 1;
                    while j < code.len()
                        && (bytes[j].is_ascii_digit()
                            || matches!(bytes[j], b'.' | b'e' | b'E' | b'_')
                            || (matches!(bytes[j], b'-' | b'+')
                                && matches!(bytes[j - 1], b'e' | b'E')))
                    {
                        j += 1;
                    }
                    out.push((offset + i, offset + j));
                    i = j;
                } else {
                    i += 1;
                }
            }
        }
        offset += line.len();
    }
    out
}

/// Every number printed on `stdout` is finite.
fn all_finite(stdout: &str) -> bool {
    !stdout
        .split(|c: char| c.is_whitespace() || c == '=' || c == ',' || c == '|')
        .any(|w| matches!(w.to_ascii_lowercase().as_str(), "nan" | "inf" | "-inf"))
}

/// Runs one mutated config; returns a complaint if it ended badly.
fn case(dir: &std::path::Path, name: &str, text: &str, mutates_duration: bool) -> Option<String> {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let mut cmd = rhcd_command();
    cmd.args(["simulate", "--config", path.to_str().unwrap()]);
    if !mutates_duration {
        cmd.args(["--duration", "2"]);
    }
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if started.elapsed().as_secs_f64() > HANG {
            let _ = child.kill();
            break None;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let mut stdout = String::new();
    let mut stderr = String::new();
    std::io::Read::read_to_string(child.stdout.as_mut().unwrap(), &mut stdout).unwrap();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    let _ = std::fs::remove_file(&path);
    let Some(status) = status else {
        return Some(format!("{name}: hung for {HANG} s"));
    };
    let lines = stderr.trim_end().lines().count();
    let ok = match status.code() {
        Some(78) => lines == 1 && stderr.starts_with("rhcd: config error: "),
        Some(0) => all_finite(&stdout),
        // A safety trip, or a run in which every solve failed (a weight or
        // a parameter no solve can work with): one line saying which.
        Some(1) => {
            lines == 1
                && (stderr.contains("rhcd: safety trip")
                    || stderr.contains("rhcd: every solve failed"))
                && all_finite(&stdout)
        }
        _ => false,
    };
    (!ok).then(|| format!("{name}: {status:?}\nstdout: {stdout}\nstderr: {stderr}"))
}

#[test]
fn every_number_of_every_config_mutated_ends_in_a_designed_way() {
    // Two busy workers take both cores: not beside a daemon under test.
    let _guard = crate::daemon::RT_LOCK
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("rhcd-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut cases = Vec::new();
    for config in CONFIGS {
        let text = std::fs::read_to_string(repo_file(config)).unwrap();
        for (k, (a, b)) in numbers(&text).into_iter().enumerate() {
            let line_start = text[..a].rfind('\n').map_or(0, |i| i + 1);
            let key = text[line_start..a]
                .split('=')
                .next()
                .unwrap()
                .trim()
                .to_string();
            for (v, value) in VALUES.iter().enumerate() {
                let mutated = format!("{}{value}{}", &text[..a], &text[b..]);
                let name = format!("{}-{k}-{v}", config.replace(['/', '.'], "_"));
                cases.push((name, mutated, key == "duration"));
            }
        }
    }
    // Counted independently (a regular expression over the values, in
    // Python): the six configs hold 17 + 21 + 21 + 25 + 38 + 42 = 164 numbers
    // (external.toml's include the digits of its addresses), so 9 × 164 =
    // 1476 cases. A config edited since must update this.
    assert_eq!(cases.len(), 1_476);
    let queue = Mutex::new(cases.into_iter());
    let failures = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                loop {
                    let next = queue.lock().unwrap().next();
                    let Some((name, text, duration)) = next else {
                        break;
                    };
                    if let Some(f) = case(&dir, &name, &text, duration) {
                        failures.lock().unwrap().push(f);
                    }
                }
            });
        }
    });
    let failures = failures.into_inner().unwrap();
    let heads: Vec<&str> = failures.iter().map(|f| f.lines().next().unwrap()).collect();
    assert!(
        failures.is_empty(),
        "{} cases ended badly:\n{}\nthe first in full:\n{}",
        failures.len(),
        heads.join("\n"),
        failures
            .iter()
            .take(3)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n---\n")
    );
}
